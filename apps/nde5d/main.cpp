// nde5d: robotic 5-axis NDE scanning from the command line.
// Exit codes: 0 success, 2 bad input (file, field or flag), 1 internal failure,
// 3 a certificate found violations, or a plan missed its min_coverage (outputs written).

#include <spdlog/sinks/stdout_color_sinks.h>
#include <spdlog/spdlog.h>

#include <unistd.h>

#include <cstdlib>
#include <iostream>
#include <new>
#include <string>

#include "commands.hpp"
#include "job_flags.hpp"
#include "nde5d/core/error.hpp"

namespace {

// A large part's arrays are hundreds of MB each (a 10M-triangle mesh, its
// edges, normals, scene, coverage samples), and with 4 kB pages much of the
// time is the kernel's page faults on first touch. glibc backs its large
// allocations with transparent huge pages when the tunable
// glibc.malloc.hugetlb=1 is set, and it reads tunables only at start-up: so
// the CLI sets it and executes itself once more (docs/scaling.md: the
// 10M-triangle plan, 24.5 s -> 18.6 s). The re-executed process gives the
// user's GLIBC_TUNABLES back to the programs it starts (Chromium).
// NDE5D_NO_HUGE_PAGES=1 leaves it out; where exec fails, the command runs
// as it is.
void use_huge_pages(char** argv) {
  constexpr const char* kWere = "NDE5D_GLIBC_TUNABLES_WERE";
  if (const char* were = std::getenv(kWere)) {  // the re-executed process
    if (*were != '\0')
      setenv("GLIBC_TUNABLES", were, 1);
    else
      unsetenv("GLIBC_TUNABLES");
    unsetenv(kWere);
    return;
  }
  if (std::getenv("NDE5D_NO_HUGE_PAGES") != nullptr) return;
  const char* given = std::getenv("GLIBC_TUNABLES");
  const std::string user = given != nullptr ? given : "";
  if (user.find("glibc.malloc.hugetlb") != std::string::npos) return;
  const std::string tunables = user + (user.empty() ? "" : ":") + "glibc.malloc.hugetlb=1";
  if (setenv(kWere, user.c_str(), 1) != 0) return;
  if (setenv("GLIBC_TUNABLES", tunables.c_str(), 1) == 0) execv("/proc/self/exe", argv);
  // Not re-executed: as it was.
  if (given != nullptr)
    setenv("GLIBC_TUNABLES", user.c_str(), 1);
  else
    unsetenv("GLIBC_TUNABLES");
  unsetenv(kWere);
}

// One line per cause, outermost first (std::throw_with_nested chains).
void print_causes(const std::exception& e) {
  std::cerr << "nde5d: error: " << e.what() << "\n";
  try {
    std::rethrow_if_nested(e);
  } catch (const std::exception& inner) {
    print_causes(inner);
  }
}

int run(int argc, char** argv) {
  spdlog::set_default_logger(spdlog::stderr_color_st("nde5d"));
  spdlog::set_pattern("nde5d: %v");

  CLI::App app{"nde5d: robotic 5-axis nondestructive-evaluation scanning"};
  app.require_subcommand(1);
  app.fallthrough();  // --quiet may follow the subcommand
  bool quiet = false;
  app.add_flag("-q,--quiet", quiet, "Print errors only");
  std::string log_json;
  app.add_option("--log-json", log_json,
                 "Write one JSON line per progress event to FILE: {step, done, total, elapsed_s}");
  nde5d::cli::Action action;
  try {  // a flag without a schema row is a bug, reported like any other
    nde5d::cli::add_reconstruct_command(app, action);
    nde5d::cli::add_plan_command(app, action);
    nde5d::cli::add_run_command(app, action);
    nde5d::cli::add_order_command(app, action);
    nde5d::cli::add_solve_command(app, action);
    nde5d::cli::add_tsp_command(app, action);
    nde5d::cli::add_post_command(app, action);
    nde5d::cli::add_check_command(app, action);
    nde5d::cli::add_simulate_command(app, action);
    nde5d::cli::add_fuse_command(app, action);
    nde5d::cli::add_view_command(app, action);
    nde5d::cli::add_options_command(app, action);
  } catch (const std::exception& e) {
    print_causes(e);
    return 1;
  }

  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    std::cerr << "nde5d: error: " << e.what() << "\n";
    return 2;
  }
  if (quiet) spdlog::set_level(spdlog::level::err);

  try {
    if (!log_json.empty()) nde5d::cli::log_progress_json(log_json);
    action();
    return 0;
  } catch (const nde5d::cli::ExitStatus& e) {
    return e.code;
  } catch (const nde5d::InputError& e) {
    print_causes(e);
    return 2;
  } catch (const std::bad_alloc&) {
    std::cerr << "nde5d: error: out of memory\n";
    return 1;
  } catch (const std::exception& e) {
    print_causes(e);
    return 1;
  }
}

}  // namespace

int main(int argc, char** argv) {
  use_huge_pages(argv);
  try {  // run() reports every failure of a command; this is for its set-up
    return run(argc, argv);
  } catch (const std::exception& e) {
    std::cerr << "nde5d: internal error: " << e.what() << "\n";
  } catch (...) {
    std::cerr << "nde5d: internal error before the command ran\n";
  }
  return 1;
}
