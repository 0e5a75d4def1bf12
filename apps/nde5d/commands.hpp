#pragma once
// The CLI's subcommands: each registers its flags and returns the action to
// run once CLI11 has parsed the command line.

#include <CLI/CLI.hpp>
#include <functional>
#include <string>

#include "nde5d/viz/scene.hpp"

namespace nde5d::cli {

using Action = std::function<void()>;

/// Thrown by an action that has finished (and written its outputs) but must
/// exit with `code`: `nde5d check` exits 3 when the path has violations.
struct ExitStatus {
  int code = 0;
};

/// `nde5d plan`: flags that mirror the job file's `mesh:` and `plan:` sections.
void add_plan_command(CLI::App& app, Action& action);

/// `nde5d run JOB`: runs every stage the job file has sections for.
void add_run_command(CLI::App& app, Action& action);

/// `nde5d reconstruct`: flags that mirror the job file's `reconstruct:` section.
void add_reconstruct_command(CLI::App& app, Action& action);

/// `nde5d order`: flags that mirror the job file's `order:` section.
void add_order_command(CLI::App& app, Action& action);

/// `nde5d check`: certifies a toolpath against the part and obstacles; exit 3 on violations.
void add_check_command(CLI::App& app, Action& action);

/// `nde5d solve`: joint solutions, reachability and scan time of a toolpath for one robot.
void add_solve_command(CLI::App& app, Action& action);

/// `nde5d post`: a robot program (Fanuc, KUKA, ABB, UR, RoboDK, CSV) for a toolpath.
void add_post_command(CLI::App& app, Action& action);

/// `nde5d fuse`: pose and readings logs into the NDE image on the part.
void add_fuse_command(CLI::App& app, Action& action);

/// `nde5d simulate`: the logs of a simulated scan over known defects.
void add_simulate_command(CLI::App& app, Action& action);

/// `nde5d view DIR`: the folder's scene.html.
void add_view_command(CLI::App& app, Action& action);
/// Writes DIR/scene.html and says what it holds (also `nde5d run`'s last step).
void write_view(const std::string& dir, const viz::Budget& budget = {});
/// Writes DIR/report.md (`md`), report.html (`html`) or nothing (`none`).
void write_report(const std::string& dir, const std::string& format);

/// `nde5d options [SECTION]`: every job-file option from the schemas.
void add_options_command(CLI::App& app, Action& action);

/// `nde5d tsp FILE.tsp`: solves a TSPLIB instance, to check against published optima.
void add_tsp_command(CLI::App& app, Action& action);

}  // namespace nde5d::cli
