#include "detail/text_scan.hpp"

namespace rtaccel::io::detail {

std::string lowercase(std::string_view s) {
  std::string out(s);
  for (char& c : out)
    if (c >= 'A' && c <= 'Z') c = static_cast<char>(c - 'A' + 'a');
  return out;
}

bool iequals(std::string_view a, std::string_view b) { return a.size() == b.size() && lowercase(a) == lowercase(b); }

std::string printable(std::string_view s, std::size_t max_len) {
  std::string out;
  for (char c : s) {
    if (out.size() >= max_len) {
      out += "...";
      break;
    }
    const auto u = static_cast<unsigned char>(c);
    out += (u < 0x20 || u == 0x7f) ? ' ' : c;
  }
  return out;
}

std::vector<std::string_view> split_words(std::string_view line) {
  std::vector<std::string_view> words;
  std::size_t i = 0;
  while (i < line.size()) {
    while (i < line.size() && (line[i] == ' ' || line[i] == '\t')) ++i;
    const std::size_t start = i;
    while (i < line.size() && line[i] != ' ' && line[i] != '\t') ++i;
    if (i > start) words.push_back(line.substr(start, i - start));
  }
  return words;
}

std::optional<std::uint64_t> parse_uint(std::string_view s, std::uint64_t max) {
  if (s.empty()) return std::nullopt;
  std::uint64_t value = 0;
  for (char c : s) {
    if (!is_digit(c)) return std::nullopt;
    value = value * 10 + static_cast<std::uint64_t>(c - '0');
    if (value > max) return std::nullopt;
  }
  return value;
}

std::string to_string(std::uint64_t v) { return std::to_string(v); }

bool has_stray_line_end(std::string_view line) {
  for (char c : line)
    if (c == '\0' || c == '\r' || c == '\f') return true;
  return false;
}

bool LineReader::next() {
  if (pos_ >= data_.size()) return false;
  const std::size_t nl = data_.find('\n', pos_);
  const std::size_t stop = nl == std::string_view::npos ? data_.size() : nl;
  line_ = data_.substr(pos_, stop - pos_);
  pos_ = nl == std::string_view::npos ? data_.size() : nl + 1;
  if (!line_.empty() && line_.back() == '\r') line_.remove_suffix(1);
  ++line_number_;
  return true;
}

}  // namespace rtaccel::io::detail
