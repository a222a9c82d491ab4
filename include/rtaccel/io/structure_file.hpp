// .rtaccel files: a built structure saved for later runs
// (rtaccel/saved_structure.hpp; format in docs/file-formats.md).
#pragma once

#include <filesystem>
#include <memory>

#include "rtaccel/accelerator.hpp"
#include "rtaccel/io/io_error.hpp"

namespace rtaccel::io {

// Writes accel (bvh4 or bvh8; others throw InvalidOptions) to `file`.
void write_structure_file(const std::filesystem::path& file, const Accelerator& accel);

// Loads a structure saved by write_structure_file, traced with options'
// threads, wide_isa and triangle_test. Any problem with the file is an
// IoError naming it: missing, unreadable, not a .rtaccel file, another
// version or layout, truncated, corrupt, or a tree the kernels could not
// trace safely.
std::unique_ptr<Accelerator> read_structure_file(const std::filesystem::path& file, const BuildOptions& options);

}  // namespace rtaccel::io
