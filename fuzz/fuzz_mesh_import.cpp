// fuzz_mesh_import_{obj,ply,off}: import_mesh (our format guards, then
// Assimp 5.2) on arbitrary bytes written to a file with the format's
// extension (RTACCEL_FUZZ_MESH_EXTENSION, set by fuzz/CMakeLists.txt).
//
// It must return a mesh or throw an IoError naming the file, nothing else:
// no crash, no other exception, no hang, no allocation out of proportion to
// the file. A returned mesh must be usable as it is: every index in range,
// and no more vertices or triangles than the file has bytes (every format
// spends at least one byte on each; a mesh bigger than that was made up
// from a count in a header).
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>

#include "io_error_check.hpp"
#include "rtaccel/io/mesh_import.hpp"
#include "scratch_file.hpp"

#ifndef RTACCEL_FUZZ_MESH_EXTENSION
#error "define RTACCEL_FUZZ_MESH_EXTENSION, e.g. \".obj\""
#endif

// Assimp 5.2's OBJ reader leaks what it had built when it gives up on a
// malformed file (tests/io/mesh_import_fuzz_test.cpp suppresses the same);
// those leaks are Assimp's, not the wrapper's.
extern "C" const char* __lsan_default_suppressions() { return "leak:libassimp.so\n"; }

namespace {

[[noreturn]] void bad_mesh(const char* what, std::size_t value, std::size_t limit) {
  std::fprintf(stderr, "import_mesh returned a bad mesh: %s (%zu, limit %zu)\n", what, value, limit);
  std::abort();
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const auto file = rtaccel::fuzz::write_scratch_file("input" RTACCEL_FUZZ_MESH_EXTENSION, data, size);
  rtaccel::TriangleMesh mesh;
  try {
    mesh = rtaccel::io::import_mesh(file);
  } catch (const rtaccel::io::IoError& error) {
    rtaccel::fuzz::check_io_error(error, file);
    return 0;
  }
  if (mesh.positions.size() > size) bad_mesh("more vertices than the file has bytes", mesh.positions.size(), size);
  if (mesh.indices.size() > size) bad_mesh("more triangles than the file has bytes", mesh.indices.size(), size);
  for (const auto& triangle : mesh.indices)
    for (std::uint32_t index : triangle)
      if (index >= mesh.positions.size()) bad_mesh("vertex index out of range", index, mesh.positions.size());
  return 0;
}
