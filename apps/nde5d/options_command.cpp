// `nde5d options [SECTION]`: every job-file option with its kind, default,
// range and meaning, from the same schemas that decode the job file.

#include <iostream>
#include <memory>
#include <string>

#include "commands.hpp"
#include "nde5d/pipeline/job.hpp"

namespace nde5d::cli {

namespace {

struct OptionsFlags {
  std::string section;
  bool is_markdown = false;
};

void print_options(const OptionsFlags& f) {
  bool found = false;
  for (const auto& [name, rows] : pipeline::job_options()) {
    if (!f.section.empty() && f.section != name) continue;
    found = true;
    if (f.is_markdown) {  // one section: its table alone, as docs/job-file.md holds it
      if (f.section.empty()) std::cout << "### `" << name << ":`\n\n";
      std::cout << pipeline::options_markdown(name) << (f.section.empty() ? "\n" : "");
      continue;
    }
    std::cout << name << ":\n";
    for (const schema::Doc& d : rows) {
      std::cout << "  " << d.key << "  [" << d.kind;
      if (!d.default_text.empty()) std::cout << ", default " << d.default_text;
      if (!d.range.empty()) std::cout << ", " << d.range;
      std::cout << "]\n      " << d.help << "\n";
    }
  }
  if (!found) throw OptionError(f.section, "no such job section");
}

}  // namespace

void add_options_command(CLI::App& app, Action& action) {
  auto f = std::make_shared<OptionsFlags>();
  CLI::App* cmd =
      app.add_subcommand("options", "List every job-file option: kind, default, range, meaning");
  cmd->add_option("section", f->section, "Only this section (plan, motion, robot, ...)");
  cmd->add_flag("--markdown", f->is_markdown, "As the tables of docs/job-file.md");
  cmd->callback([f, &action] { action = [f] { print_options(*f); }; });
}

}  // namespace nde5d::cli
