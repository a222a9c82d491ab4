// Opening, reading and writing files with IoError messages that name the
// file and the reason, shared by the mesh and ray-file readers and writers.
// Internal: not installed.
#pragma once

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <string>

namespace rtaccel::io::detail {

// The system's explanation of the last failed call, or a fallback when errno
// was not set (the iostreams do not promise to set it).
std::string system_reason(int err, const char* fallback);

// Opens `in` on a file that must be an existing, readable regular file,
// positioned at its start, and returns its size: the size of the stream
// actually opened, not a second look-up by name.
std::uint64_t open_regular_file(const std::filesystem::path& file, std::ifstream& in);

// The whole file, `size` bytes as reported by open_regular_file.
std::string read_file_bytes(const std::filesystem::path& file, std::uint64_t size);

// Up to the first `n` bytes of the file.
std::string read_file_head(const std::filesystem::path& file, std::size_t n);

// Creates or truncates `file` for binary writing; a missing parent directory
// is reported as such rather than as the system's "no such file".
std::ofstream open_for_writing(const std::filesystem::path& file);

// Flushes and closes `out`, reporting a failure of either: a full disk often
// shows only then.
void finish_writing(const std::filesystem::path& file, std::ofstream& out);

}  // namespace rtaccel::io::detail
