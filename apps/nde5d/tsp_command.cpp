// `nde5d tsp FILE.tsp`: solves a TSPLIB instance with the organizer's tour
// solver, so its lengths can be checked against published optima.

#include <spdlog/fmt/fmt.h>

#include <climits>
#include <cmath>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>

#include "commands.hpp"
#include "nde5d/core/error.hpp"
#include "nde5d/order/tour.hpp"
#include "nde5d/order/tsplib.hpp"

namespace nde5d::cli {

namespace {

struct TspFlags {
  std::string file;
  std::string method = "auto";
  double time_s = 10.0;
  long long seed = 1;
  std::optional<long> max_kicks;  // not given: no kick budget
  bool is_json = false;
};

order::Method parse_method(const std::string& name) {
  constexpr const char* kChoices = "use auto, greedy, local_search or exact";
  order::Method method{};
  try {
    method = order::method_from_string(name);
  } catch (const InputError&) {
    throw OptionError("--method", "unknown method '" + name + "'; " + kChoices);
  }
  if (method == order::Method::zigzag || method == order::Method::line_by_line)
    throw OptionError("--method",
                      "'" + name + "' orders rows, it is not a tour method; " + kChoices);
  return method;
}

// Flags are checked before the file is read, so a bad flag is reported even
// when the file is bad too.
order::SolveOptions solve_options(const TspFlags& f) {
  if (!std::isfinite(f.time_s) || f.time_s <= 0.0)
    throw OptionError("--time",
                      fmt::format("must be a positive number of seconds, got {}", f.time_s));
  if (f.seed < 0 || f.seed > static_cast<long long>(UINT_MAX))
    throw OptionError("--seed", fmt::format("must be in 0..{}, got {}", UINT_MAX, f.seed));
  if (f.max_kicks && *f.max_kicks < 0)
    throw OptionError("--max-kicks",
                      fmt::format("must be >= 0 (omit it for no limit), got {}", *f.max_kicks));
  order::SolveOptions options;
  options.local_search.time_limit_s = f.time_s;
  options.local_search.seed = static_cast<unsigned>(f.seed);
  options.local_search.max_kicks = f.max_kicks.value_or(-1);
  return options;
}

void run_tsp(const TspFlags& f) {
  const order::Method method = parse_method(f.method);
  const order::SolveOptions options = solve_options(f);
  const order::TsplibInstance inst = order::read_tsplib(f.file);
  const order::TourResult result = order::solve_tour(inst.cost, method, options);
  const std::string_view method_name = order::to_string(result.method);
  if (f.is_json) {
    nlohmann::ordered_json j;
    j["name"] = inst.name;
    j["length"] = result.length;
    j["method"] = method_name;
    j["seconds"] = result.seconds;
    j["tour"] = result.tour;
    std::cout << j.dump() << "\n";
  } else {
    std::cout << fmt::format("{}: length {} (method {}, {:.3f} s, {} nodes)\n", inst.name,
                             result.length, method_name, result.seconds, inst.cost.size());
  }
  std::cout.flush();
}

}  // namespace

void add_tsp_command(CLI::App& app, Action& action) {
  auto flags = std::make_shared<TspFlags>();
  CLI::App* cmd = app.add_subcommand(
      "tsp", "Solve a TSPLIB instance (closed tour) and print its length under TSPLIB's rounding");
  cmd->add_option("file", flags->file, "TSPLIB .tsp file (EUC_2D, CEIL_2D, ATT or GEO)")
      ->required();
  cmd->add_option("--method", flags->method, "auto | greedy | local_search | exact")
      ->capture_default_str();
  cmd->add_option("--time", flags->time_s, "Local-search wall-clock budget, seconds")
      ->capture_default_str();
  cmd->add_option("--seed", flags->seed, "Seed of the local search's kicks")->capture_default_str();
  cmd->add_option_function<long>(
      "--max-kicks", [flags](const long& n) { flags->max_kicks = n; },
      "Kick budget (a fixed count is deterministic; default: until --time)");
  cmd->add_flag("--json", flags->is_json,
                "Print one JSON line: name, length, method, seconds, tour (0-based)");
  cmd->callback([flags, &action] { action = [flags] { run_tsp(*flags); }; });
}

}  // namespace nde5d::cli
