#include "gnuplot.hpp"

#include <cstdio>
#include <cstdlib>
#include <fmt/format.h>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <sys/wait.h>
#include <unistd.h>

#include "interrupt_cleanup.hpp"

namespace qbal::cli {

namespace fs = std::filesystem;

bool gnuplot_available() { return std::system("command -v gnuplot >/dev/null 2>&1") == 0; }

void run_gnuplot(const std::string& script, const std::vector<fs::path>& outputs) {
  const fs::path dir = fs::temp_directory_path();
  const std::string stem = fmt::format("qbal-gnuplot-{}-{}", ::getpid(), reinterpret_cast<std::uintptr_t>(&script));
  const fs::path script_path = dir / (stem + ".gp");
  const fs::path log_path = dir / (stem + ".log");
  const RemoveOnInterrupt interrupted_script(script_path), interrupted_log(log_path);
  {
    std::ofstream out(script_path);
    out << script;
    if (!out) throw std::runtime_error(fmt::format("cannot write gnuplot script {}", script_path.string()));
  }
  const std::string command = fmt::format("gnuplot '{}' >'{}' 2>&1", script_path.string(), log_path.string());
  const int status = std::system(command.c_str());
  std::ostringstream log;
  log << std::ifstream(log_path).rdbuf();
  std::error_code ec;
  fs::remove(script_path, ec);
  fs::remove(log_path, ec);
  if (status != 0 || !WIFEXITED(status) || WEXITSTATUS(status) != 0)
    throw std::runtime_error(fmt::format("gnuplot failed (is gnuplot-nox installed?): {}", log.str()));
  for (const auto& p : outputs)
    if (!fs::exists(p) || fs::file_size(p) == 0)
      throw std::runtime_error(fmt::format("gnuplot wrote no {}: {}", p.string(), log.str()));
}

}  // namespace qbal::cli
