#pragma once
// The default raster orders of the thesis: line-by-line (Algorithm 4.1) and
// zig-zag / boustrophedon (Algorithm 4.2). The full organizer (greedy,
// local search, exact) builds on these as its baseline.

#include <array>
#include <string_view>
#include <utility>

#include "nde5d/core/enum_names.hpp"
#include "nde5d/core/toolpath.hpp"

namespace nde5d::order {

enum class RowOrder {
  zigzag,        ///< alternate rows run in opposite directions
  line_by_line,  ///< every row runs the same way, with a return move between rows
};

std::string_view to_string(RowOrder order);
/// Throws InputError on an unknown name.
RowOrder row_order_from_string(std::string_view name);

/// Orders surface waypoints by segment, then row, then position along the
/// row: ascending col for line-by-line; for zig-zag the k-th non-empty row of
/// each segment runs ascending when k is even and descending when odd (so a
/// row with no hits does not break the alternation). Stable and idempotent.
/// Throws InputError if the path holds a waypoint that is not `surface`.
Toolpath order_rows(Toolpath path, RowOrder order);

}  // namespace nde5d::order

template <>
struct nde5d::EnumNames<nde5d::order::RowOrder> {
  static constexpr std::array<std::pair<nde5d::order::RowOrder, std::string_view>, 2> names{
      {{nde5d::order::RowOrder::zigzag, "zigzag"},
       {nde5d::order::RowOrder::line_by_line, "line_by_line"}}};
};
