#pragma once
// Private to io: the text scanning the mesh readers share. It works on a
// memory-mapped buffer with explicit whitespace rules (not std::isspace,
// which depends on the locale), because each reader must accept exactly
// what Open3D's parser behind it will.

#include <charconv>
#include <cstddef>
#include <cstdlib>
#include <string>
#include <string_view>
#include <system_error>
#include <type_traits>

namespace nde5d::io {

// Whitespace = space, tab, CR, VT, FF (and newline for is_space).
inline bool is_blank(char c) {
  return c == ' ' || c == '\t' || c == '\r' || c == '\v' || c == '\f';
}
inline bool is_space(char c) { return is_blank(c) || c == '\n'; }

/// Parses a number at `p` (optional leading '+'); advances `p` past it.
template <class T>
bool parse_number(const char*& p, const char* end, T& value) {
  const char* q = p;
  if (q < end && *q == '+') ++q;
  auto [ptr, ec] = std::from_chars(q, end, value);
  if constexpr (std::is_floating_point_v<T>) {
    // Overflow and underflow: let strtod pick +-inf or the denormal/zero.
    if (ec == std::errc::result_out_of_range) {
      const std::string token(q, ptr);
      value = static_cast<T>(std::strtod(token.c_str(), nullptr));
      p = ptr;
      return true;
    }
  }
  if (ec != std::errc() || ptr == q) return false;
  p = ptr;
  return true;
}

/// One line of a text file, with a cursor.
struct Line {
  const char* p;
  const char* end;
  void skip_blanks() {
    while (p < end && is_blank(*p)) ++p;
  }
  bool at_end() {
    skip_blanks();
    return p >= end;
  }
  std::string_view word() {
    skip_blanks();
    const char* b = p;
    while (p < end && !is_blank(*p)) ++p;
    return {b, static_cast<size_t>(p - b)};
  }
  template <class T>
  bool number(T& v) {
    skip_blanks();
    return parse_number(p, end, v);
  }
};

/// Iterates the lines of [data, data + size), counting from 1.
class LineReader {
 public:
  LineReader(const char* data, size_t size) : p_(data), end_(data + size) {}
  /// The next line, without its '\n'; false at the end of the buffer.
  bool next(Line& line);
  [[nodiscard]] size_t number() const { return number_; }
  [[nodiscard]] const char* position() const { return p_; }

 private:
  const char* p_;
  const char* end_;
  size_t number_ = 0;
};

/// True if every character is printable ASCII other than space.
bool is_printable_word(std::string_view w);

/// `w` quoted for an error message (cut at 40 characters), or "binary data".
std::string shown(std::string_view w);

}  // namespace nde5d::io
