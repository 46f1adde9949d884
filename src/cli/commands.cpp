#include "commands.hpp"

#include <filesystem>
#include <fmt/format.h>

namespace qbal::cli {

CLI::Option* add_problem_file(CLI::App& cmd, std::string& file) {
  return cmd.add_option("FILE", file, "problem file (TOML, see docs/problems.md)")->required();
}

std::string output_dir(const std::string& given_out, std::string_view input, std::string_view verb) {
  if (!given_out.empty()) return given_out;
  if (input.empty()) return std::string(verb);
  return std::filesystem::path(input).stem().string() + "-" + std::string(verb);
}

CLI::Option* add_out_option(CLI::App& cmd, std::string& out, std::string_view input_name) {
  const std::string verb = cmd.get_name();
  const std::string default_dir = input_name.empty() ? std::string(verb) : fmt::format("<{} stem>-{}", input_name, verb);
  return cmd
      .add_option("--out", out,
                  fmt::format("directory for the outputs, created if missing\n(default: {} in the working directory)",
                              default_dir))
      ->type_name("DIR")
      ->check([](const std::string& dir) {
        return dir.empty() ? std::string("an empty DIR names no directory: give one, or . for the working directory")
                           : std::string();
      });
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
  register_propagate_command(app);
}

}  // namespace qbal::cli
