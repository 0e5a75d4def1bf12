#pragma once
// The thesis' "segmented scan": runs of stops that must stay intact (one
// approach, one region, one raster row) are ordered as units, and each one is
// entered at whichever end shortens the transit.

#include <optional>
#include <vector>

#include "nde5d/order/cost.hpp"

namespace nde5d::order {

struct SegmentOrder {
  std::vector<int> order;      ///< segment indices in visiting order
  std::vector<bool> reversed;  ///< per visited position: run that segment backwards
  double transit = 0.0;        ///< cost of the moves between segments (and from `start`)
};

/// Orders `segments` (each a non-empty list of stop indices into `cost`) to
/// minimise the transit cost between the end of one and the start of the
/// next, starting from stop `start` when given (a home position, say; it
/// belongs to no segment). Exact (dynamic programming over subsets and entry
/// ends) up to 12 segments; above, greedy by nearest free end, then 2-opt
/// and reversal moves over the segment sequence (without `start`, greedy
/// begins with segment 0 entered forward), kept only if no worse than the
/// input order. Never changes a segment's inner order. Throws InputError for
/// an empty segment, or a stop or `start` outside the cost.
SegmentOrder order_segments(const Cost& cost, const std::vector<std::vector<int>>& segments,
                            std::optional<int> start = std::nullopt);

/// The stops in the order `result` visits them. Throws InputError for a
/// result that does not match `segments`.
std::vector<int> flatten(const std::vector<std::vector<int>>& segments, const SegmentOrder& result);

}  // namespace nde5d::order
