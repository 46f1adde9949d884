#pragma once
// What the tests that signal a running qbal share: starting it in the background in a process group
// of its own, with the interrupts at their defaults and a private TMPDIR, waiting for it, and the
// set of files an output directory holds, byte for byte.
#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstdio>
#include <chrono>
#include <cstring>
#include <filesystem>
#include <fmt/format.h>
#include <map>
#include <string>
#include <string_view>
#include <thread>
#include <vector>

#include "cli/workflow_cli.hpp"

namespace signal_cli {

namespace fs = std::filesystem;

// Name -> bytes of every entry of a directory (a subdirectory reads as empty).
using FileSet = std::map<std::string, std::string>;

inline FileSet read_set(const fs::path& dir) {
  FileSet set;
  if (fs::exists(dir))
    for (const auto& entry : fs::directory_iterator(dir))
      set[entry.path().filename().string()] = entry.is_regular_file() ? workflow_cli::slurp(entry.path()) : "";
  return set;
}

inline void write_set(const fs::path& dir, const FileSet& set) {
  fs::remove_all(dir);
  fs::create_directories(dir);
  for (const auto& [name, bytes] : set) workflow_cli::write(dir / name, bytes);
}

// The names of a set, for messages.
inline std::string names(const FileSet& set) {
  std::string text;
  for (const auto& entry : set) text += (text.empty() ? "" : " ") + entry.first;
  return text;
}

inline std::vector<std::string> with_out(std::vector<std::string> args, const fs::path& out) {
  args.insert(args.end(), {"--out", out.string()});
  return args;
}

// qbal map of the paper's LEO case on an n x n grid of e and g, without --out.
inline std::vector<std::string> leo_map(int n, bool pictures) {
  std::vector<std::string> args{"map", std::string(QBAL_SOURCE_DIR) + "/problems/leo_paper.toml", "--x", "e", "--y",
                                "g_deg", "--nx", std::to_string(n), "--ny", std::to_string(n)};
  if (!pictures) args.emplace_back("--no-picture");
  return args;
}

// A cases file of `rows` orbits for qbal batch (about 300 bytes of results.csv each).
inline std::string many_cases(int rows) {
  std::string text = "a_km,e,i_deg,h_deg,g_deg\n";
  for (int k = 0; k < rows; ++k)
    text += fmt::format("{},{},{},{},{}\n", 7000 + k % 500, 0.01 + 0.0001 * (k % 900), 1 + k % 170, k % 360,
                        7 * k % 360);
  return text;
}

// For messages: which of `old` and `fresh` each file of `now` is, or its size.
inline std::string compare(const FileSet& now, const FileSet& old, const FileSet& fresh) {
  std::string text;
  for (const auto& [name, bytes] : now) {
    const bool is_old = old.contains(name) && old.at(name) == bytes;
    const bool is_new = fresh.contains(name) && fresh.at(name) == bytes;
    text += fmt::format("{}{}: {}", text.empty() ? "" : ", ", name,
                        is_old ? "old" : is_new ? "new" : fmt::format("neither ({} bytes)", bytes.size()));
  }
  return text;
}

// Starts the qbal under test with `args`, TMPDIR set to `tmpdir` (and the variables `changes` set), stdout to /dev/null and stderr
// to `err`. SIGINT, SIGTERM and SIGHUP are at their defaults and unblocked whatever this test
// inherited (qbal leaves an ignored one ignored, by design), and the child leads a process group
// of its own (its pid), so that a signal can reach it together with its gnuplot, as Ctrl-C does.
inline pid_t spawn_qbal(const std::vector<std::string>& args, const fs::path& tmpdir, const fs::path& err,
                        workflow_cli::EnvChanges changes = {}) {
  std::vector<std::string> storage{QBAL_CLI};
  storage.insert(storage.end(), args.begin(), args.end());
  std::vector<char*> argv;
  for (std::string& a : storage) argv.push_back(a.data());
  argv.push_back(nullptr);
  changes["TMPDIR"] = tmpdir.string();
  std::vector<std::string> env;
  for (const auto& [name, value] : changes) env.push_back(name + "=" + value);
  for (char** e = environ; *e != nullptr; ++e) {
    const std::string_view entry(*e);
    if (!changes.contains(std::string(entry.substr(0, entry.find('='))))) env.emplace_back(entry);
  }
  std::vector<char*> envp;
  for (std::string& e : env) envp.push_back(e.data());
  envp.push_back(nullptr);
  posix_spawnattr_t attributes;
  posix_spawnattr_init(&attributes);
  sigset_t interrupts, none;
  sigemptyset(&interrupts);
  for (const int s : {SIGINT, SIGTERM, SIGHUP}) sigaddset(&interrupts, s);
  sigemptyset(&none);
  posix_spawnattr_setsigdefault(&attributes, &interrupts);
  posix_spawnattr_setsigmask(&attributes, &none);
  posix_spawnattr_setpgroup(&attributes, 0);
  posix_spawnattr_setflags(&attributes, POSIX_SPAWN_SETSIGDEF | POSIX_SPAWN_SETSIGMASK | POSIX_SPAWN_SETPGROUP);
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_addopen(&actions, STDOUT_FILENO, "/dev/null", O_WRONLY, 0);
  posix_spawn_file_actions_addopen(&actions, STDERR_FILENO, err.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0600);
  pid_t pid = 0;
  const int failed = posix_spawn(&pid, QBAL_CLI, &actions, &attributes, argv.data(), envp.data());
  posix_spawn_file_actions_destroy(&actions);
  posix_spawnattr_destroy(&attributes);
  return failed == 0 ? pid : -1;
}

// A line per process of group `group`: pid, state, the kernel function it waits in, command line
// (from /proc, which every Linux has, unlike ps).
inline std::string process_group(pid_t group) {
  std::string text = fmt::format("process group {}:\n", group);
  for (const auto& entry : fs::directory_iterator("/proc")) {
    const std::string stat = workflow_cli::slurp(entry.path() / "stat");
    const std::size_t after_name = stat.rfind(')');
    if (after_name == std::string::npos) continue;
    char state = '?';
    int parent = 0, process_group_id = 0;
    if (std::sscanf(stat.c_str() + after_name + 1, " %c %d %d", &state, &parent, &process_group_id) != 3 ||
        process_group_id != group)
      continue;
    std::string command = workflow_cli::slurp(entry.path() / "cmdline");
    std::replace(command.begin(), command.end(), '\0', ' ');
    text += fmt::format("  {} {} waiting in {}: {}\n", entry.path().filename().string(), state,
                        workflow_cli::slurp(entry.path() / "wchan"), command);
  }
  return text;
}

// How child `pid` (a spawn_qbal, leading its own process group) ended.
struct Ending {
  int status = 0;     // as waitpid gives it
  std::string hung;   // when it was still running after the limit: ps of its group, before the group was killed
};

// Waits for child `pid` to end, at most `limit`: a hung run (qbal once waited for good on a gnuplot
// deadlocked in its own SIGINT handler) is then a failure that says what was left running, not a
// test that CI ends at its timeout with nothing said.
inline Ending wait_for(pid_t pid, std::chrono::seconds limit = std::chrono::seconds(120)) {
  Ending ending;
  const auto deadline = std::chrono::steady_clock::now() + limit;
  for (;;) {
    const pid_t ended = ::waitpid(pid, &ending.status, WNOHANG);
    if (ended == pid || (ended < 0 && errno != EINTR)) return ending;
    if (std::chrono::steady_clock::now() > deadline) break;
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  }
  ending.hung = process_group(pid);
  ::kill(-pid, SIGKILL);
  while (::waitpid(pid, &ending.status, 0) < 0 && errno == EINTR) {
  }
  return ending;
}

inline std::string describe_status(int status) {
  if (WIFEXITED(status)) return "exit " + std::to_string(WEXITSTATUS(status));
  if (WIFSIGNALED(status)) return std::string("killed by ") + ::strsignal(WTERMSIG(status));
  return "status " + std::to_string(status);
}

}  // namespace signal_cli
