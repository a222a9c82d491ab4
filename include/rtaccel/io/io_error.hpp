// The one error type of the I/O layer: its message names the file and the problem,
// e.g. "rays.rays: truncated: header says 1000 rays (32016 bytes) but the file has 512 bytes".
#pragma once

#include <filesystem>
#include <stdexcept>
#include <string>

namespace rtaccel::io {

class IoError : public std::runtime_error {
 public:
  IoError(const std::filesystem::path& file, const std::string& problem)
      : std::runtime_error(file.string() + ": " + problem), file_(file) {}
  const std::filesystem::path& file() const { return file_; }

 private:
  std::filesystem::path file_;
};

}  // namespace rtaccel::io
