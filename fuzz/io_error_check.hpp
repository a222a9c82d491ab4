// What every rejection by the I/O layer must look like: an IoError whose
// message is one line that starts with the file's path (docs/file-formats.md,
// docs/mesh-import.md). Anything else is a finding.
#pragma once

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <string>

#include "rtaccel/io/io_error.hpp"

namespace rtaccel::fuzz {

inline void check_io_error(const io::IoError& error, const std::filesystem::path& file) {
  const std::string message = error.what();
  const std::string prefix = file.string() + ": ";
  const bool names_file = message.compare(0, prefix.size(), prefix) == 0 && message.size() > prefix.size();
  const bool one_line = message.find_first_of("\n\r") == std::string::npos;
  // A message quoting a whole hostile file would not be "one clear line".
  const bool bounded = message.size() <= prefix.size() + 1000;
  if (!names_file || !one_line || !bounded) {
    std::fprintf(stderr, "IoError message is not one line naming the file (names file: %d, one line: %d, length %zu):\n%s\n",
                 names_file, one_line, message.size(), message.c_str());
    std::abort();
  }
}

}  // namespace rtaccel::fuzz
