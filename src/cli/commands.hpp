#pragma once
// Each subcommand registers itself on the application; its callback prints the result and throws
// InputError for bad input (exit 2) or anything else for a failure (exit 3), see main.cpp.
#include <CLI/CLI.hpp>
#include <string>
#include <vector>

namespace qbal::cli {

void register_eval_command(CLI::App& app);
void register_batch_command(CLI::App& app);
void register_map_command(CLI::App& app);
void register_region_command(CLI::App& app);
void register_figures_command(CLI::App& app);
void register_limits_command(CLI::App& app);
void register_optimize_command(CLI::App& app);

// All of the above, in the order `qbal --help` lists them: the executable's options, and the ones
// the CLI fuzz target parses with.
void register_commands(CLI::App& app);

// The problem file every verb that reads one takes first, named alike in each one's usage line
// ("qbal map [OPTIONS] FILE"); required.
CLI::Option* add_problem_file(CLI::App& cmd, std::string& file);
// The same for a verb that takes one or more ("qbal optimize [OPTIONS] FILE..."); required.
CLI::Option* add_problem_files(CLI::App& cmd, std::vector<std::string>& files);

}  // namespace qbal::cli
