#include "detail/file_access.hpp"

#include <algorithm>
#include <cerrno>
#include <system_error>

#include "rtaccel/io/io_error.hpp"

namespace rtaccel::io::detail {

namespace fs = std::filesystem;

std::string system_reason(int err, const char* fallback) {
  if (err == 0) return fallback;
  return std::generic_category().message(err);
}

std::uint64_t open_regular_file(const fs::path& file, std::ifstream& in) {
  std::error_code ec;
  const fs::file_status status = fs::status(file, ec);
  if (ec || !fs::exists(status)) {
    if (ec && ec != std::errc::no_such_file_or_directory)
      throw IoError(file, "cannot open for reading: " + ec.message());
    throw IoError(file, "cannot open for reading: no such file");
  }
  if (fs::is_directory(status)) throw IoError(file, "cannot read: it is a directory, not a file");
  if (!fs::is_regular_file(status)) throw IoError(file, "cannot read: not a regular file");

  errno = 0;
  in.open(file, std::ios::binary);
  if (!in) throw IoError(file, "cannot open for reading: " + system_reason(errno, "open failed"));

  in.seekg(0, std::ios::end);
  const std::streamoff end = in.tellg();
  in.seekg(0, std::ios::beg);
  if (!in || end < 0) throw IoError(file, "cannot determine the file size");
  return static_cast<std::uint64_t>(end);
}

std::string read_file_bytes(const fs::path& file, std::uint64_t size) {
  if (size > std::string().max_size()) throw IoError(file, "too large to read into memory");
  std::string data(static_cast<std::size_t>(size), '\0');
  std::ifstream in(file, std::ios::binary);
  in.read(data.data(), static_cast<std::streamsize>(size));
  if (!in || static_cast<std::uint64_t>(in.gcount()) != size)
    throw IoError(file, "read error (did the file change while reading?)");
  return data;
}

std::string read_file_head(const fs::path& file, std::size_t n) {
  std::string data(n, '\0');
  std::ifstream in(file, std::ios::binary);
  in.read(data.data(), static_cast<std::streamsize>(n));
  data.resize(static_cast<std::size_t>(std::max<std::streamsize>(0, in.gcount())));
  return data;
}

std::ofstream open_for_writing(const fs::path& file) {
  errno = 0;
  std::ofstream out(file, std::ios::binary | std::ios::trunc);
  if (!out) {
    const int err = errno;
    std::error_code ec;
    const fs::path parent = file.parent_path();
    if (!parent.empty() && !fs::is_directory(parent, ec))
      throw IoError(file, "cannot open for writing: directory " + parent.string() + " does not exist");
    throw IoError(file, "cannot open for writing: " + system_reason(err, "open failed"));
  }
  return out;
}

void finish_writing(const fs::path& file, std::ofstream& out) {
  errno = 0;
  out.flush();
  if (!out) throw IoError(file, "write failed: " + system_reason(errno, "stream error"));
  out.close();
  if (!out) throw IoError(file, "write failed when closing: " + system_reason(errno, "stream error"));
}

}  // namespace rtaccel::io::detail
