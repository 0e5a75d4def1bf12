#include "text_scanner.hpp"

#include <algorithm>
#include <cstring>

namespace nde5d::io {

bool LineReader::next(Line& line) {
  if (p_ >= end_) return false;
  const char* nl = static_cast<const char*>(std::memchr(p_, '\n', static_cast<size_t>(end_ - p_)));
  const char* e = nl ? nl : end_;
  line = Line{p_, e};
  p_ = nl ? nl + 1 : end_;
  ++number_;
  return true;
}

bool is_printable_word(std::string_view w) {
  return std::all_of(w.begin(), w.end(), [](char c) {
    const auto u = static_cast<unsigned char>(c);
    return u >= 0x21 && u < 0x7f;
  });
}

std::string shown(std::string_view w) {
  if (!is_printable_word(w)) return "binary data";
  // Appended, not concatenated: GCC 12 warns falsely (-Wrestrict) on the
  // inlined "'" + std::string(...) here.
  std::string out = "'";
  out.append(w.substr(0, 40));
  if (w.size() > 40) out += "...";
  return out += '\'';
}

}  // namespace nde5d::io
