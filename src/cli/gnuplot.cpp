#include "gnuplot.hpp"

#include <algorithm>
#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fcntl.h>
#include <fmt/format.h>
#include <fstream>
#include <optional>
#include <spawn.h>
#include <sstream>
#include <stdexcept>
#include <string_view>
#include <utility>
#include <sys/wait.h>
#include <unistd.h>

#include "interrupt_cleanup.hpp"

extern char** environ;

namespace qbal::cli {

namespace fs = std::filesystem;

// Looked up here, as posix_spawnp will, rather than with std::system("command -v gnuplot"): system()
// ignores SIGINT while its shell runs, so a Ctrl-C then was lost, and the shell it killed read as
// "no gnuplot", which a finished run then wrote into its report.
bool gnuplot_available() {
  const char* path = std::getenv("PATH");
  const std::string_view dirs = path != nullptr ? path : "/bin:/usr/bin";
  for (std::size_t begin = 0; begin <= dirs.size();) {
    const std::size_t end = std::min(dirs.find(':', begin), dirs.size());
    const fs::path dir = end == begin ? fs::path(".") : fs::path(dirs.substr(begin, end - begin));
    std::error_code ec;
    if (fs::is_regular_file(dir / "gnuplot", ec) && ::access((dir / "gnuplot").c_str(), X_OK) == 0) return true;
    begin = end + 1;
  }
  return false;
}

std::string gnuplot_quote(std::string_view text) {
  std::string out = "\"";
  for (const char c : text) {
    if (c == '\\' || c == '"') out += '\\';
    if (c == '\n') out += "\\n";
    else out += c;
  }
  return out + "\"";
}

std::string png_and_svg(const PictureFiles& files, std::string_view settings, std::string_view body) {
  std::string script;
  for (const auto& [terminal, path] : {std::pair{"pngcairo", &files.png}, std::pair{"svg", &files.svg}})
    script += fmt::format("reset\n{}set terminal {} size {},{} font 'DejaVu Sans,{}' noenhanced\nset output {}\n{}",
                          settings, terminal, files.width_px, files.height_px, files.font_pt,
                          gnuplot_quote(path->string()), body);
  return script + "unset output\n";
}

std::string csv_picture_script(const fs::path& png, const fs::path& svg, int width_px, int height_px,
                               std::string_view settings, std::string_view body) {
  constexpr int figure_font_pt = 11;
  return png_and_svg({png, svg, width_px, height_px, figure_font_pt}, fmt::format("set encoding utf8\nset datafile separator comma\n{}", settings),
                     fmt::format("{}\n", body));
}

std::string footnote_label(std::string_view text) {
  return fmt::format("set label 1 {} at screen 0.01, screen 0.02 font ',8'\n",
                     gnuplot_quote(fmt::format("qbal {} · {}", QBAL_VERSION, text)));
}

void run_gnuplot(const std::string& script, const std::vector<fs::path>& outputs) {
  const fs::path dir = fs::temp_directory_path();
  const std::string stem = fmt::format("qbal-gnuplot-{}-{}", ::getpid(), reinterpret_cast<std::uintptr_t>(&script));
  const fs::path script_path = dir / (stem + ".gp");
  const fs::path log_path = dir / (stem + ".log");
  const RemoveOnInterrupt interrupted_script(script_path), interrupted_log(log_path);
  {
    std::ofstream out(script_path);
    out << script;
    if (!out) {
      std::error_code ec;
      fs::remove(script_path, ec);  // a part of it may be there (a full TMPDIR)
      throw std::runtime_error(fmt::format("cannot write gnuplot script {}", script_path.string()));
    }
  }
  // posix_spawn, not std::system: system() ignores SIGINT in qbal while gnuplot runs, so a Ctrl-C
  // sent to qbal alone would be lost, and qbal could not pass a signal on to gnuplot.
  posix_spawn_file_actions_t actions;
  // Each step is checked: unchecked, a failed one (ENOMEM) would have started gnuplot with its
  // output on qbal's own stdout instead of the log the failure message quotes.
  const int actions_error = posix_spawn_file_actions_init(&actions);
  int spawn_error = actions_error;
  if (spawn_error == 0)
    spawn_error =
        posix_spawn_file_actions_addopen(&actions, STDOUT_FILENO, log_path.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0600);
  if (spawn_error == 0) spawn_error = posix_spawn_file_actions_adddup2(&actions, STDOUT_FILENO, STDERR_FILENO);
  std::string program = "gnuplot", script_argument = script_path.string();
  char* argv[] = {program.data(), script_argument.data(), nullptr};
  pid_t pid = 0;
  std::optional<KillChildOnInterrupt> kill_on_interrupt;
  if (spawn_error == 0) {
    // Registered before an interrupt can end qbal: one that came between the spawn and the
    // registration left gnuplot running (seen under load, 2 in 60 runs of the signals test). The
    // child starts with the mask qbal had, not this one.
    const InterruptsBlocked until_registered;
    posix_spawnattr_t attributes;
    spawn_error = posix_spawnattr_init(&attributes);
    if (spawn_error == 0) {
      // Without the mask set, gnuplot would start with the interrupts blocked: refused, not run.
      spawn_error = posix_spawnattr_setsigmask(&attributes, &until_registered.mask_before());
      if (spawn_error == 0) spawn_error = posix_spawnattr_setflags(&attributes, POSIX_SPAWN_SETSIGMASK);
      if (spawn_error == 0) spawn_error = posix_spawnp(&pid, "gnuplot", &actions, &attributes, argv, environ);
      posix_spawnattr_destroy(&attributes);
    }
    if (spawn_error == 0) kill_on_interrupt.emplace(pid);
  }
  if (actions_error == 0) posix_spawn_file_actions_destroy(&actions);
  int status = 0;
  if (spawn_error == 0) {
    // Waited for but not reaped while the handler may kill it: until waitpid below, the pid is
    // gnuplot's (a zombie's) and cannot have been given to another process.
    siginfo_t ended{};
    while (::waitid(P_PID, static_cast<id_t>(pid), &ended, WEXITED | WNOWAIT) < 0 && errno == EINTR) {
    }
    kill_on_interrupt.reset();
    while (::waitpid(pid, &status, 0) < 0 && errno == EINTR) {
    }
  }
  std::ostringstream log;
  log << std::ifstream(log_path).rdbuf();
  std::error_code ec;
  fs::remove(script_path, ec);
  fs::remove(log_path, ec);
  if (spawn_error != 0)
    throw std::runtime_error(fmt::format("cannot run gnuplot{}: {}",
                                         spawn_error == ENOENT ? " (is gnuplot-nox installed?)" : "",
                                         std::strerror(spawn_error)));
  if (!WIFEXITED(status) || WEXITSTATUS(status) != 0)
    throw std::runtime_error(fmt::format("gnuplot failed ({}): {}",
                                         WIFEXITED(status) ? fmt::format("exit status {}", WEXITSTATUS(status))
                                                           : fmt::format("killed by signal {}", WTERMSIG(status)),
                                         log.str()));
  for (const auto& p : outputs)
    if (!fs::exists(p) || fs::file_size(p) == 0)
      throw std::runtime_error(fmt::format("gnuplot wrote no {}: {}", p.string(), log.str()));
}

}  // namespace qbal::cli
