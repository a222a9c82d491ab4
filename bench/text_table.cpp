#include "bench/text_table.hpp"

#include <algorithm>
#include <cstddef>
#include <sstream>

namespace rtaccel::bench {

std::string markdown_escape(const std::string& text) {
  if (text.rfind("![", 0) == 0) return text;
  std::string out;
  for (char c : text) {
    if (c == '*' || c == '|' || c == '_') out.push_back('\\');
    out.push_back(c);
  }
  return out;
}

std::string Table::text() const {
  std::vector<std::size_t> widths(headers.size());
  for (std::size_t c = 0; c < headers.size(); ++c) widths[c] = headers[c].size();
  for (const auto& row : rows) {
    for (std::size_t c = 0; c < row.size(); ++c) widths[c] = std::max(widths[c], row[c].size());
  }
  std::ostringstream out;
  auto line = [&](const std::vector<std::string>& cells) {
    std::string text;
    for (std::size_t c = 0; c < cells.size(); ++c) {
      const std::string pad(widths[c] - cells[c].size(), ' ');
      if (c != 0) text += "  ";
      text += right[c] ? pad + cells[c] : cells[c] + pad;
    }
    while (!text.empty() && text.back() == ' ') text.pop_back();
    out << "  " << text << '\n';
  };
  line(headers);
  std::vector<std::string> rule;
  for (std::size_t w : widths) rule.emplace_back(w, '-');
  line(rule);
  for (const auto& row : rows) line(row);
  return out.str();
}

std::string Table::markdown() const {
  std::ostringstream out;
  out << '|';
  for (const std::string& h : headers) out << ' ' << h << " |";
  out << "\n|";
  for (std::size_t c = 0; c < headers.size(); ++c) out << (right[c] ? "---:|" : "---|");
  out << '\n';
  for (const auto& row : rows) {
    out << '|';
    for (const std::string& cell : row) out << ' ' << markdown_escape(cell) << " |";
    out << '\n';
  }
  return out.str();
}

}  // namespace rtaccel::bench
