#pragma once
// Building messages and file text.

#include <string>
#include <string_view>

namespace nde5d {

/// The concatenation of `parts` (strings, views, literals). GCC 12 warns
/// falsely (-Wrestrict) on chains of `"literal" + std::string`; this sidesteps it.
template <typename... Parts>
std::string cat(const Parts&... parts) {
  std::string s;
  (s.append(std::string_view(parts)), ...);
  return s;
}

}  // namespace nde5d
