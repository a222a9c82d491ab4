# A standalone program that uses an installed rtaccel:
#
#   cmake --install build --prefix /opt/rtaccel
#   cmake -S examples -B build-example -DCMAKE_PREFIX_PATH=/opt/rtaccel
#   cmake --build build-example
#   build-example/trace_mesh bunny.off        # or a scene spec: uniform:10000
cmake_minimum_required(VERSION 3.20)
project(rtaccel_example LANGUAGES CXX)

find_package(rtaccel 0.1 REQUIRED COMPONENTS io)

add_executable(trace_mesh trace_mesh.cpp)
target_compile_features(trace_mesh PRIVATE cxx_std_20)
target_link_libraries(trace_mesh PRIVATE rtaccel::rtaccel rtaccel::io)
