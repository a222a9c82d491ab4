#include "scratch_file.hpp"

#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <iterator>
#include <system_error>

namespace rtaccel::fuzz {
namespace {

namespace fs = std::filesystem;

// A directory of this process's own (mkdtemp), so parallel fuzzers
// (-jobs, -fork) never share a file.
fs::path make_scratch_dir() {
  std::error_code ec;
  const fs::path base = fs::is_directory("/dev/shm", ec) ? fs::path("/dev/shm") : fs::temp_directory_path();
  std::string pattern = (base / "rtaccel-fuzz-XXXXXX").string();
  if (mkdtemp(pattern.data()) == nullptr) harness_failure("cannot create a scratch directory under " + base.string());
  return pattern;
}

struct ScratchDir {
  fs::path path = make_scratch_dir();
  ~ScratchDir() {
    std::error_code ec;
    fs::remove_all(path, ec);
  }
};

}  // namespace

void harness_failure(const std::string& what) {
  std::fprintf(stderr, "fuzz harness: %s\n", what.c_str());
  std::abort();
}

fs::path scratch_path(const std::string& name) {
  static const ScratchDir dir;
  return dir.path / name;
}

fs::path write_scratch_file(const std::string& name, const std::uint8_t* data, std::size_t size) {
  const fs::path file = scratch_path(name);
  std::ofstream out(file, std::ios::binary | std::ios::trunc);
  if (size > 0) out.write(reinterpret_cast<const char*>(data), static_cast<std::streamsize>(size));
  out.close();
  if (!out) harness_failure("cannot write " + file.string());
  return file;
}

std::string read_whole_file(const fs::path& file) {
  std::ifstream in(file, std::ios::binary);
  if (!in) harness_failure("cannot read " + file.string());
  return std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
}

}  // namespace rtaccel::fuzz
