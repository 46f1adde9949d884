#pragma once
// Each subcommand registers itself on the application; its callback prints the result and throws
// InputError for bad input (exit 2) or anything else for a failure (exit 3), see main.cpp.
#include <CLI/CLI.hpp>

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

}  // namespace qbal::cli
