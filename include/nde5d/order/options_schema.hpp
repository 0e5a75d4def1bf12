#pragma once
// The `order:` options as a schema (nde5d/core/schema.hpp).

#include "nde5d/core/schema.hpp"
#include "nde5d/order/organizer.hpp"

namespace nde5d::order {

/// OrderOptions: method, weight, lambda, closed, keep_start, keep_end, keep,
/// time_limit, seed, max_kicks, exact_max_n.
const schema::Schema<OrderOptions>& order_options_schema();

}  // namespace nde5d::order
