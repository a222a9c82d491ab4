// Saving a built structure and loading it back: the .rtaccel format
// (docs/file-formats.md), so that a batch job over a large mesh loads its
// structure instead of rebuilding it. The file holds the tree and its
// triangles; tracing a loaded structure needs no mesh. rtaccel/io has the
// file-level calls (read_structure_file, write_structure_file).
#pragma once

#include <cstddef>
#include <memory>
#include <span>
#include <stdexcept>
#include <vector>

#include "rtaccel/accelerator.hpp"

namespace rtaccel {

// A .rtaccel file's bytes are not a structure this build can load: another
// format or version, truncated, corrupt (checksum), or a tree that breaks
// what the kernels rely on. The message says which.
class InvalidStructure : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// The structure as a .rtaccel file holds it. bvh4 and bvh8 can be saved;
// any other structure throws InvalidOptions.
std::vector<std::byte> save_structure(const Accelerator& accel);

// A structure from a .rtaccel file's bytes. The tree is the file's; options
// give what is chosen at trace time: threads, wide_isa and triangle_test
// (the builder options are ignored). Throws InvalidStructure; never reads
// outside `bytes`, and allocates at most about their size.
std::unique_ptr<Accelerator> load_structure(std::span<const std::byte> bytes, const BuildOptions& options);

}  // namespace rtaccel
