#include "commands.hpp"

namespace qbal::cli {

CLI::Option* add_problem_file(CLI::App& cmd, std::string& file) {
  return cmd.add_option("FILE", file, "problem file (TOML, see docs/problems.md)")->required();
}

CLI::Option* add_problem_files(CLI::App& cmd, std::vector<std::string>& files) {
  return cmd.add_option("FILE", files, "problem files (TOML, see docs/problems.md), one or more")->required();
}

void register_commands(CLI::App& app) {
  register_eval_command(app);
  register_batch_command(app);
  register_map_command(app);
  register_region_command(app);
  register_figures_command(app);
  register_limits_command(app);
  register_optimize_command(app);
}

}  // namespace qbal::cli
