// Signals a running qbal meets, each reproduced on purpose: a write beyond the file-size limit
// (SIGXFSZ), an interrupt between two renames of a commit (strace injects it there), an interrupt
// while a gnuplot that will not die of it draws, and the temporaries a killed run leaves for the
// next one to remove.
#include <gtest/gtest.h>

#include <fmt/format.h>
#include <unistd.h>

#include <chrono>
#include <string>
#include <thread>
#include <vector>

#include "cli/signal_cli.hpp"
#include "cli/workflow_cli.hpp"

namespace {

using namespace signal_cli;
using workflow_cli::CliRun;
using workflow_cli::ScratchDir;

const std::string cases_example = std::string(QBAL_SOURCE_DIR) + "/problems/cases_example.csv";

std::string write_big_cases(const ScratchDir& dir) {
  workflow_cli::write(dir / "big.csv", many_cases(20000));
  return (dir / "big.csv").string();
}

// The set `args` writes into `out` when it runs to the end.
FileSet complete_set(const std::vector<std::string>& args, const fs::path& out) {
  const CliRun run = workflow_cli::qbal(with_out(args, out));
  EXPECT_EQ(run.exit_code, 0) << run.err;
  return read_set(out);
}

struct Case {
  std::string what;
  std::vector<std::string> old_args, new_args;
  std::string first_file;  // the output a failed write names
};

std::vector<Case> cases(const ScratchDir& dir) {
  return {{"map", leo_map(5, false), leo_map(100, false), "map_e_g_deg.csv"},
          {"batch", {"batch", cases_example}, {"batch", write_big_cases(dir)}, "results.csv"}};
}

// Old code: SIGXFSZ's default action killed qbal, and its temporary stayed in the output directory.
TEST(SignalsCli, AWriteBeyondTheFileSizeLimitExitsThreeAndLeavesTheOldSetAlone) {
  const ScratchDir dir;
  for (const Case& c : cases(dir)) {
    const fs::path out = dir / (c.what + "_out"), tmp = dir / (c.what + "_tmp");
    const FileSet old = complete_set(c.old_args, out);
    ASSERT_FALSE(old.empty());
    fs::create_directories(tmp);
    // 64 KiB (bash counts in 1024-byte blocks); SIGXFSZ is at its default, as a shell leaves it.
    const CliRun run =
        workflow_cli::qbal_after("ulimit -f 64; export TMPDIR=" + tmp.string(), with_out(c.new_args, out));
    EXPECT_EQ(run.exit_code, 3) << c.what << ": " << run.err;
    EXPECT_NE(run.err.find((out / c.first_file).string()), std::string::npos) << run.err;
    EXPECT_NE(run.err.find("File too large"), std::string::npos) << run.err;
    EXPECT_TRUE(read_set(out) == old) << c.what << ": the directory holds " << compare(read_set(out), old, old);
    EXPECT_TRUE(workflow_cli::files_in(tmp).empty()) << c.what << ": " << workflow_cli::files_in(tmp).front();
  }
}

bool strace_works() { return workflow_cli::run({"strace", "-o", "/dev/null", "true"}).exit_code == 0; }

// strace delivers the signal as the `when`-th rename returns, i.e. between two renames of the
// commit (map renames its CSV, then its JSON; batch results.csv, report.html, results.json).
// Old code: the handler ran there, and the directory was left half new, half old.
TEST(SignalsCli, AnInterruptBetweenTheRenamesOfACommitWaitsForTheWholeSet) {
  if (!workflow_cli::on_path("strace") || !strace_works()) GTEST_SKIP() << "strace is missing or cannot trace here";
  const ScratchDir dir;
  const std::vector<Case> all = cases(dir);
  struct Injection {
    std::size_t workload;
    const char* signal;
    int when;
  };
  for (const Injection& injection : {Injection{0, "INT", 1}, Injection{1, "TERM", 1}, Injection{1, "HUP", 2}}) {
    const Case& c = all[injection.workload];
    const std::string what = fmt::format("{}, SIG{} after rename {}", c.what, injection.signal, injection.when);
    const fs::path out = dir / "out", reference = dir / "reference", tmp = dir / "tmp", log = dir / "strace.log";
    for (const fs::path& d : {out, reference, tmp}) fs::remove_all(d);
    fs::create_directories(tmp);
    const FileSet old = complete_set(c.old_args, out);
    const FileSet fresh = complete_set(c.new_args, reference);
    ASSERT_TRUE(old != fresh) << what;
    const std::string renames = "rename,renameat,renameat2";
    std::vector<std::string> argv{"strace", "-o", log.string(), "-e", "trace=" + renames, "-e",
                                  fmt::format("inject={}:signal={}:when={}", renames, injection.signal, injection.when),
                                  QBAL_CLI};
    for (const std::string& a : with_out(c.new_args, out)) argv.push_back(a);
    workflow_cli::run(argv, {{"TMPDIR", tmp.string()}});
    const std::string trace = workflow_cli::slurp(log);
    ASSERT_NE(trace.find(fmt::format("+++ killed by SIG{} +++", injection.signal)), std::string::npos)
        << what << ": qbal was not ended by the signal:\n" << trace;
    EXPECT_TRUE(read_set(out) == fresh) << what << ": the directory holds " << compare(read_set(out), old, fresh);
    EXPECT_TRUE(workflow_cli::files_in(tmp).empty()) << what << ": " << workflow_cli::files_in(tmp).front();
  }
}

// A gnuplot that an interrupt does not end (the real one can deadlock in its own SIGINT handler,
// which allocates memory). qbal must still end, of the signal it got, and take gnuplot with it.
// Old code: qbal passed the SIGINT on and waited for good for a gnuplot that never died of it.
TEST(SignalsCli, AnInterruptEndsAGnuplotThatWouldNotDieOfIt) {
  const ScratchDir dir;
  const fs::path out = dir / "out", tmp = dir / "tmp", bin = dir / "bin", started = dir / "gnuplot_started";
  fs::create_directories(tmp);
  fs::create_directories(bin);
  workflow_cli::write(bin / "gnuplot", fmt::format("#!/bin/sh\ntrap '' INT TERM HUP\necho $$ > '{}'\n"
                                                   "while :; do sleep 0.05; done\n", started.string()));
  fs::permissions(bin / "gnuplot", fs::perms::owner_all);
  const pid_t pid = spawn_qbal(with_out(leo_map(5, true), out), tmp, dir / "map.err", workflow_cli::path_first(bin));
  ASSERT_GT(pid, 0);
  std::string gnuplot_pid;
  for (int k = 0; k < 30000 && gnuplot_pid.empty(); ++k) {
    const std::string text = workflow_cli::slurp(started);
    if (!text.empty() && text.back() == '\n') gnuplot_pid = text.substr(0, text.size() - 1);
    else std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  ASSERT_FALSE(gnuplot_pid.empty()) << "the stand-in gnuplot never started: " << workflow_cli::slurp(dir / "map.err");
  ::kill(pid, SIGINT);
  const Ending ending = wait_for(pid, std::chrono::seconds(30));
  ASSERT_TRUE(ending.hung.empty()) << "qbal did not end within 30 s of SIGINT, so killed:\n" << ending.hung;
  EXPECT_TRUE(WIFSIGNALED(ending.status) && WTERMSIG(ending.status) == SIGINT) << describe_status(ending.status);
  const bool outlived = fs::exists(fs::path("/proc") / gnuplot_pid);
  EXPECT_FALSE(outlived) << "gnuplot " << gnuplot_pid << " outlived qbal";
  if (outlived) ::kill(std::stoi(gnuplot_pid), SIGKILL);  // it ignores the rest, and would loop for good
  EXPECT_TRUE(workflow_cli::files_in(tmp).empty()) << workflow_cli::files_in(tmp).front();
  EXPECT_FALSE(fs::exists(out / "map_e_g_deg.csv"));
}

// A batch killed outright (SIGKILL) while results.csv is being streamed leaves its temporary,
// ".results.csv.tmp-PID-RANDOM-HOST". The next run, of any verb writing there, removes it, and only
// it: a temporary of a live process, one from another host and other hidden files stay.
// Old code: nothing removed it (and its name did not say the host).
TEST(SignalsCli, TheNextRunRemovesTheTemporariesOfKilledRunsOnly) {
  const ScratchDir dir;
  const fs::path out = dir / "out", tmp = dir / "tmp";
  fs::create_directories(tmp);
  const pid_t pid = spawn_qbal({"batch", write_big_cases(dir), "--out", out.string()}, tmp, dir / "batch.err");
  ASSERT_GT(pid, 0);
  const std::string prefix = ".results.csv.tmp-";
  std::string stale;
  for (int k = 0; k < 30000 && stale.empty(); ++k) {
    for (const auto& [name, bytes] : read_set(out))
      if (name.rfind(prefix, 0) == 0) stale = name;
    if (stale.empty()) std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  ::kill(-pid, SIGKILL);
  const int status = wait_for(pid).status;
  ASSERT_FALSE(stale.empty()) << "no temporary appeared while the batch ran: " << describe_status(status);
  ASSERT_TRUE(WIFSIGNALED(status) && WTERMSIG(status) == SIGKILL) << describe_status(status);
  ASSERT_TRUE(fs::exists(out / stale));
  // ".results.csv.tmp-PID-RANDOM-HOST": the same name with another PID or another host.
  const std::string rest = stale.substr(prefix.size());
  const std::size_t after_pid = rest.find('-'), after_random = rest.find('-', after_pid + 1);
  ASSERT_NE(after_random, std::string::npos) << stale;
  ASSERT_EQ(rest.substr(0, after_pid), std::to_string(pid)) << stale;
  const std::string host = rest.substr(after_random + 1);
  const std::vector<std::string> kept{prefix + std::to_string(::getpid()) + "-7-" + host,  // this test: alive
                                      prefix + "1-7-" + host,                               // init: alive
                                      prefix + std::to_string(pid) + "-7-" + host + "x",    // another host
                                      ".results.csv.keep"};
  for (const std::string& name : kept) workflow_cli::write(out / name, name);

  const CliRun next = workflow_cli::qbal(with_out(leo_map(5, false), out), {{"TMPDIR", tmp.string()}});
  ASSERT_EQ(next.exit_code, 0) << next.err;
  const FileSet after = read_set(out);
  EXPECT_FALSE(after.contains(stale)) << stale;
  for (const std::string& name : kept) {
    ASSERT_TRUE(after.contains(name)) << name;
    EXPECT_EQ(after.at(name), name);
  }
  EXPECT_TRUE(after.contains("map_e_g_deg.csv"));
}

}  // namespace
