#include "nde5d/order/options_schema.hpp"

namespace nde5d::order {

const schema::Schema<OrderOptions>& order_options_schema() {
  using schema::Range;
  static const schema::Schema<OrderOptions> s = [] {
    schema::Schema<OrderOptions> t;
    t.choice("method", &OrderOptions::method, "Organizer; auto keeps the shortest of those tried");
    t.choice("weight", &OrderOptions::weight,
             "Cost of a move: metres, metres + lambda x radians, or seconds (needs robot:)");
    // metres per radian, written like a length ("5 cm" per radian)
    t.length("lambda", &OrderOptions::lambda_m_per_rad, Range::at_least(0),
             "With weight: pose, metres charged per radian of tool rotation");
    t.boolean("closed", &OrderOptions::closed, "Return to the first waypoint at the end");
    t.boolean("keep_start", &OrderOptions::keep_start, "The first waypoint stays first");
    t.boolean("keep_end", &OrderOptions::keep_end, "The last waypoint stays last");
    t.choice("keep", &OrderOptions::keep,
             "Runs kept intact and ordered as units (each entered at either end)");
    t.duration(
        "time_limit", [](OrderOptions& o) -> double& { return o.solve.local_search.time_limit_s; },
        Range::above(0), "Local search budget (wall clock)");
    t.integer(
        "seed", [](OrderOptions& o) -> unsigned& { return o.solve.local_search.seed; }, 0,
        4294967295, "Seed of the local search's kicks");
    t.integer(
        "max_kicks", [](OrderOptions& o) -> long& { return o.solve.local_search.max_kicks; }, -1,
        1'000'000'000, "Kick budget (-1: until the time limit); a count is deterministic");
    t.integer(
        "exact_max_n", [](OrderOptions& o) -> int& { return o.solve.exact_max_n; }, 1, 24,
        "Largest set solved exactly (Held-Karp)");
    t.check([](const OrderOptions& o, const std::string& field) {
      if (o.closed && o.keep_end)
        throw OptionError(field + ".keep_end", "a closed tour ends where it starts");
    });
    return t;
  }();
  return s;
}

}  // namespace nde5d::order
