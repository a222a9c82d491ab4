// The readers under test take a path, so each fuzz input is written to a
// file first: one file per process, in a private directory on a RAM disk
// (/dev/shm where it exists), removed when the process exits normally.
#pragma once

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <string>

namespace rtaccel::fuzz {

// The path of this process's scratch file `name` (a bare file name).
std::filesystem::path scratch_path(const std::string& name);

// Overwrites the scratch file `name` with the bytes and returns its path.
// Aborts (a harness failure, not a finding) if it cannot be written.
std::filesystem::path write_scratch_file(const std::string& name, const std::uint8_t* data, std::size_t size);

// The whole content of a file; aborts if it cannot be read.
std::string read_whole_file(const std::filesystem::path& file);

// Prints "fuzz harness: <what>" and aborts.
[[noreturn]] void harness_failure(const std::string& what);

}  // namespace rtaccel::fuzz
