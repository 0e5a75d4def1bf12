#include "nde5d/io/npy.hpp"

#include <bit>
#include <charconv>

#include "nde5d/core/error.hpp"
#include "nde5d/core/text.hpp"

namespace nde5d::io {

static_assert(std::endian::native == std::endian::little,
              ".npy reading assumes a little-endian host");

// The header dict, e.g. {'descr': '<i2', 'fortran_order': False, 'shape': (10, 2048), }
NpyHeader parse_npy_header(std::string_view b, const std::string& source) {
  if (b.size() < 10 || b.substr(0, 6) != "\x93NUMPY")
    throw FileError(source, "not a .npy file (no \\x93NUMPY magic)");
  const auto major = static_cast<unsigned char>(b[6]);
  size_t len = 0, start = 0;
  if (major == 1) {
    len = static_cast<unsigned char>(b[8]) |
          (static_cast<size_t>(static_cast<unsigned char>(b[9])) << 8);
    start = 10;
  } else if (major == 2 || major == 3) {
    if (b.size() < 12) throw FileError(source, "truncated .npy header");
    for (int k = 0; k < 4; ++k)
      len |= static_cast<size_t>(static_cast<unsigned char>(b[8 + k])) << (8 * k);
    start = 12;
  } else {
    throw FileError(source, cat(".npy version ", std::to_string(major), " is not 1, 2 or 3"));
  }
  if (start + len > b.size()) throw FileError(source, "truncated .npy header");
  const std::string_view h = b.substr(start, len);
  NpyHeader out;
  out.data_offset = start + len;
  auto value_after = [&](std::string_view key) -> size_t {
    const size_t k = h.find(key);
    if (k == std::string_view::npos) throw FileError(source, cat("the .npy header has no ", key));
    size_t p = h.find(':', k);
    if (p == std::string_view::npos) throw FileError(source, "malformed .npy header");
    ++p;
    while (p < h.size() && h[p] == ' ') ++p;
    return p;
  };
  size_t p = value_after("'descr'");
  if (p < h.size() && h[p] == '[') {  // a structured dtype: its field list
    const size_t close = h.find(']', p);
    if (close == std::string_view::npos) throw FileError(source, "malformed descr");
    for (const char c : h.substr(p, close + 1 - p))
      if (c != ' ') out.descr += c;
  } else {
    if (p >= h.size() || (h[p] != '\'' && h[p] != '"')) throw FileError(source, "malformed descr");
    const size_t q = h.find(h[p], p + 1);
    if (q == std::string_view::npos) throw FileError(source, "malformed descr");
    out.descr = std::string(h.substr(p + 1, q - p - 1));
  }
  p = value_after("'fortran_order'");
  out.fortran = h.substr(p, 4) == "True";
  p = value_after("'shape'");
  if (p >= h.size() || h[p] != '(') throw FileError(source, "malformed shape");
  const size_t close = h.find(')', p);
  if (close == std::string_view::npos) throw FileError(source, "malformed shape");
  std::string_view dims = h.substr(p + 1, close - p - 1);
  while (!dims.empty()) {
    while (!dims.empty() && (dims.front() == ' ' || dims.front() == ',')) dims.remove_prefix(1);
    if (dims.empty()) break;
    size_t v = 0;
    const auto [end, ec] = std::from_chars(dims.data(), dims.data() + dims.size(), v);
    if (ec != std::errc()) throw FileError(source, "malformed shape");
    out.shape.push_back(v);
    dims.remove_prefix(static_cast<size_t>(end - dims.data()));
  }
  return out;
}

std::string npy_header_bytes(std::string_view descr, std::string_view shape) {
  std::string header = cat("{'descr': ", std::string(descr),
                           ", 'fortran_order': False, 'shape': ", std::string(shape), ", }");
  const size_t total = 10 + header.size() + 1;
  header.append((64 - total % 64) % 64, ' ');
  header += '\n';
  std::string out = "\x93NUMPY";
  out += '\x01';
  out += '\x00';
  out += static_cast<char>(header.size() & 0xFF);
  out += static_cast<char>(header.size() >> 8);
  out += header;
  return out;
}

}  // namespace nde5d::io
