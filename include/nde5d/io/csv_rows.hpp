#pragma once
// Reading the CSV tables nde5d writes (toolpath.csv, joints.csv): one header
// line that must match, then rows of comma-separated fields, each error
// naming the file and line.

#include <charconv>
#include <cmath>
#include <functional>
#include <string>
#include <string_view>
#include <type_traits>
#include <vector>

#include "nde5d/core/error.hpp"

namespace nde5d::io {

/// Calls `row(where, fields)` for every row after the header, `where` being
/// "<source>:<line>"; CR line ends are dropped and blank lines skipped.
/// Throws FileError naming `source` for an empty text or another header.
void for_each_csv_row(const std::string& text, const std::string& source, std::string_view header,
                      const std::function<void(const std::string& where,
                                               const std::vector<std::string_view>& fields)>& row);

/// `field` as a T (an integer, or a finite floating-point number). Throws
/// InputError "<where>: field '<name>' is not a number: '<text>'" (or "is
/// not finite").
template <typename T>
T csv_number(std::string_view field, const std::string& where, const char* name) {
  T value{};
  const auto [end, ec] = std::from_chars(field.data(), field.data() + field.size(), value);
  if (ec != std::errc() || end != field.data() + field.size())
    throw InputError(where + ": field '" + name + "' is not a number: '" + std::string(field) +
                     "'");
  if constexpr (std::is_floating_point_v<T>)
    if (!std::isfinite(value)) throw InputError(where + ": field '" + name + "' is not finite");
  return value;
}

}  // namespace nde5d::io
