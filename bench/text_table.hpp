// A table that prints as aligned text (the terminal) or as Markdown
// (report.md), so that both show the same cells.
#pragma once

#include <string>
#include <vector>

namespace rtaccel::bench {

// Markdown would read "naive*" as the start of emphasis; images ("![...")
// are left alone.
std::string markdown_escape(const std::string& text);

struct Table {
  std::vector<std::string> headers;
  std::vector<bool> right;  // right-aligned columns
  std::vector<std::vector<std::string>> rows;

  // Columns padded to their widest cell, a dashed rule under the headers,
  // every line indented by two spaces.
  std::string text() const;
  // A pipe table; the cells (not the headers) markdown_escape()d.
  std::string markdown() const;
};

}  // namespace rtaccel::bench
