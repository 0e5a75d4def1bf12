#include "nde5d/io/csv_rows.hpp"

#include <sstream>

namespace nde5d::io {

void for_each_csv_row(const std::string& text, const std::string& source, std::string_view header,
                      const std::function<void(const std::string& where,
                                               const std::vector<std::string_view>& fields)>& row) {
  std::istringstream in(text);
  std::string line;
  size_t line_no = 0;
  std::vector<std::string_view> fields;
  while (std::getline(in, line)) {
    ++line_no;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (line_no == 1) {
      if (line != header)
        throw FileError(source, "line 1: expected the header '" + std::string(header) + "'");
      continue;
    }
    if (line.empty()) continue;
    fields.clear();
    const std::string_view view = line;
    for (size_t start = 0;;) {
      const size_t comma = view.find(',', start);
      fields.push_back(view.substr(start, comma == std::string_view::npos ? comma : comma - start));
      if (comma == std::string_view::npos) break;
      start = comma + 1;
    }
    row(source + ":" + std::to_string(line_no), fields);
  }
  if (line_no == 0) throw FileError(source, "empty file (no header)");
}

}  // namespace nde5d::io
