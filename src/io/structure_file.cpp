#include "rtaccel/io/structure_file.hpp"

#include <cstddef>
#include <fstream>
#include <span>
#include <vector>

#include "detail/file_access.hpp"
#include "rtaccel/saved_structure.hpp"

namespace rtaccel::io {

void write_structure_file(const std::filesystem::path& file, const Accelerator& accel) {
  const std::vector<std::byte> bytes = save_structure(accel);
  std::ofstream out = detail::open_for_writing(file);
  out.write(reinterpret_cast<const char*>(bytes.data()), static_cast<std::streamsize>(bytes.size()));
  detail::finish_writing(file, out);
}

std::unique_ptr<Accelerator> read_structure_file(const std::filesystem::path& file, const BuildOptions& options) {
  std::ifstream in;
  const std::uint64_t size = detail::open_regular_file(file, in);
  in.close();
  // The whole file is the structure: reading it allocates its size, no more.
  const std::string data = detail::read_file_bytes(file, size);
  try {
    return load_structure(std::as_bytes(std::span(data.data(), data.size())), options);
  } catch (const InvalidStructure& error) {
    throw IoError(file, error.what());
  }
}

}  // namespace rtaccel::io
