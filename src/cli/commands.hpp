#pragma once
// Each subcommand registers itself on the application; its callback prints the result and throws
// InputError for bad input (exit 2) or anything else for a failure (exit 3), see main.cpp.
#include <CLI/CLI.hpp>
#include <string>
#include <string_view>
#include <vector>

namespace qbal::cli {

void register_eval_command(CLI::App& app);
void register_batch_command(CLI::App& app);
void register_map_command(CLI::App& app);
void register_region_command(CLI::App& app);
void register_figures_command(CLI::App& app);
void register_limits_command(CLI::App& app);
void register_optimize_command(CLI::App& app);
void register_propagate_command(CLI::App& app);

// All of the above, in the order `qbal --help` lists them: the executable's options, and the ones
// the CLI fuzz target parses with.
void register_commands(CLI::App& app);

// The problem file every verb that reads one takes first, named alike in each one's usage line
// ("qbal map [OPTIONS] FILE"); required.
CLI::Option* add_problem_file(CLI::App& cmd, std::string& file);
// The same for a verb that takes one or more ("qbal optimize [OPTIONS] FILE..."); required.
CLI::Option* add_problem_files(CLI::App& cmd, std::vector<std::string>& files);

// Where a verb writes its files: `given_out` (--out), or without it the directory
// "<input stem>-<verb>" in the working directory (problems/leo_paper.toml -> leo_paper-map), one
// rule for map, limits and batch, so that no run scatters files into the working directory or
// overwrites another verb's; without an input (figures reads none), "<verb>".
std::string output_dir(const std::string& given_out, std::string_view input, std::string_view verb);
// The --out option of every verb that writes files, its help saying output_dir's default for the
// verb `cmd`, whose input its usage line calls `input_name` ("FILE", "CASES"; empty for none). An
// empty DIR is refused: it would name no directory.
CLI::Option* add_out_option(CLI::App& cmd, std::string& out, std::string_view input_name);

}  // namespace qbal::cli
