#include "nde5d/order/raster_order.hpp"

#include <algorithm>
#include <string>

#include "nde5d/core/error.hpp"

namespace nde5d::order {

std::string_view to_string(RowOrder order) { return enum_name(order); }

RowOrder row_order_from_string(std::string_view name) {
  if (const auto order = enum_from_name<RowOrder>(name)) return *order;
  throw InputError("unknown row order '" + std::string(name) +
                   "' (expected zigzag or line_by_line)");
}

Toolpath order_rows(Toolpath path, RowOrder order) {
  auto& w = path.waypoints;
  for (size_t i = 0; i < w.size(); ++i)
    if (w[i].kind != WaypointKind::surface)
      throw InputError("order_rows: waypoint " + std::to_string(i) + " is a " +
                       std::string(to_string(w[i].kind)) +
                       " waypoint; only surface rows are ordered");
  const auto by_row = [](const Waypoint& a, const Waypoint& b) {
    return std::tie(a.segment, a.row, a.col) < std::tie(b.segment, b.row, b.col);
  };
  // The planner emits rows in order already; sorting 200-byte waypoints
  // that need no sorting would cost seconds at a million.
  if (!std::is_sorted(w.begin(), w.end(), by_row)) std::stable_sort(w.begin(), w.end(), by_row);
  if (order == RowOrder::line_by_line) return path;

  int rows_in_segment = 0;
  for (size_t begin = 0; begin < w.size();) {
    size_t end = begin;
    while (end < w.size() && w[end].segment == w[begin].segment && w[end].row == w[begin].row)
      ++end;
    if (begin == 0 || w[begin].segment != w[begin - 1].segment) rows_in_segment = 0;
    if (rows_in_segment % 2 == 1)
      std::reverse(w.begin() + static_cast<long>(begin), w.begin() + static_cast<long>(end));
    ++rows_in_segment;
    begin = end;
  }
  return path;
}

}  // namespace nde5d::order
