# The core library: structures and single-ray queries (standard library only),
# batch queries on oneTBB.
add_library(rtaccel
  mesh.cpp
  accelerator.cpp
  closest_point.cpp
  closest_point/closest_point_portable.cpp
  closest_point/closest_point_avx2.cpp
  all_hits.cpp
  saved_structure.cpp
  naive/naive_accelerator.cpp
  bvh/median_builder.cpp
  bvh/parallel_build.cpp
  bvh/binned_sah_builder.cpp
  bvh/morton_builder.cpp
  bvh/morton_order.cpp
  bvh/sweep_sah_builder.cpp
  bvh/spatial_split_builder.cpp
  bvh/spatial_split_binning.cpp
  bvh/bvh2.cpp
  bvh/huge_pages.cpp
  bvh/refit.cpp
  bvh/bvh2_accelerator.cpp
  bvh/wide_bvh.cpp
  bvh/wide_collapse.cpp
  bvh/wide_shape.cpp
  bvh/wide_accelerator.cpp
  bvh/wide_serialize.cpp
  bvh/wide_kernel_portable.cpp
  bvh/wide_kernel_avx2.cpp
  bvh/wide_kernel_avx512.cpp
  bvh/ray_order.cpp
  grid/grid_builder.cpp
  grid/grid_accelerator.cpp
  scene/affine.cpp
  scene/scene.cpp
  scene/scene_queries.cpp
)
add_library(rtaccel::rtaccel ALIAS rtaccel)
target_include_directories(rtaccel PUBLIC
  $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_compile_features(rtaccel PUBLIC cxx_std_20)
target_link_libraries(rtaccel PRIVATE TBB::tbb)
rtaccel_set_warnings(rtaccel)
# The wide kernels pass vectors to always-inline helpers only; the ABI note
# GCC gives for 32-byte vectors in a baseline (non-AVX) unit does not apply.
# -ffp-contract=off: no fused multiply-add anywhere, so every structure's
# float arithmetic is the same (the kernels must match the scalar tests to the bit).
target_compile_options(rtaccel PRIVATE -Wno-psabi -ffp-contract=off)
