// qbal map and qbal batch killed at seeded random times, 50 times each, with SIGINT (to the process
// group, as Ctrl-C sends it, gnuplot included), SIGTERM (to qbal alone, as kill PID sends it) and
// SIGKILL (to the group). The output directory holds a complete "old" set from a run with other
// settings before each kill. After SIGINT or SIGTERM it must hold the old set or the new one, byte
// for byte, and nothing else, and TMPDIR nothing of qbal's. After SIGKILL temporaries may stay; the
// next run must remove them and leave its own set whole. The kill times are seeded; the checks hold
// whatever the timing (a run that finished before its signal must simply have left the new set).
#include <gtest/gtest.h>

#include <array>
#include <fmt/format.h>
#include <chrono>
#include <iostream>
#include <random>
#include <string>
#include <thread>
#include <vector>

#include "cli/signal_cli.hpp"
#include "cli/workflow_cli.hpp"

namespace {

using namespace signal_cli;
using workflow_cli::CliRun;
using workflow_cli::ScratchDir;

struct Workload {
  std::vector<std::string> old_args, new_args;  // without --out
};

void kill_repeatedly(const Workload& workload, unsigned seed, int kills) {
  const ScratchDir dir;
  const fs::path out = dir / "out", tmp = dir / "tmp", err = dir / "stderr.txt";
  fs::create_directories(tmp);
  const workflow_cli::EnvChanges private_tmp{{"TMPDIR", tmp.string()}};
  const CliRun first = workflow_cli::qbal(with_out(workload.old_args, out), private_tmp);
  ASSERT_EQ(first.exit_code, 0) << first.err;
  const FileSet old = read_set(out);
  // The new set, and how long a run takes on this machine now: the kill times span it.
  const auto start = std::chrono::steady_clock::now();
  const CliRun reference = workflow_cli::qbal(with_out(workload.new_args, dir / "reference"), private_tmp);
  const std::chrono::duration<double> duration = std::chrono::steady_clock::now() - start;
  ASSERT_EQ(reference.exit_code, 0) << reference.err;
  const FileSet fresh = read_set(dir / "reference");
  ASSERT_EQ(names(old), names(fresh));
  ASSERT_TRUE(old != fresh) << "the two settings must give different files";

  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> at(0.0, 1.2 * duration.count());
  constexpr std::array<int, 3> signals{SIGINT, SIGTERM, SIGKILL};
  int left_old = 0, left_new = 0, finished_first = 0, kills_leaving_temporaries = 0;
  for (int k = 0; k < kills; ++k) {
    const int signal = signals[static_cast<std::size_t>(k) % signals.size()];
    const double delay = at(rng);
    const std::string what = fmt::format("kill {} ({} after {:.3f} s)", k, ::strsignal(signal), delay);
    if (read_set(out) != old) write_set(out, old);
    const pid_t pid = spawn_qbal(with_out(workload.new_args, out), tmp, err);
    ASSERT_GT(pid, 0) << what;
    std::this_thread::sleep_for(std::chrono::duration<double>(delay));
    ::kill(signal == SIGTERM ? pid : -pid, signal);
    const Ending ending = wait_for(pid);
    ASSERT_TRUE(ending.hung.empty()) << what << ": still running after its time limit, so killed:\n" << ending.hung;
    const int status = ending.status;
    const bool finished = WIFEXITED(status) && WEXITSTATUS(status) == 0;
    finished_first += finished;
    ASSERT_TRUE(finished || (WIFSIGNALED(status) && WTERMSIG(status) == signal))
        << what << ": " << describe_status(status) << "\n" << workflow_cli::slurp(err);
    const FileSet now = read_set(out);
    if (signal != SIGKILL) {
      left_old += now == old;
      left_new += now == fresh;
      ASSERT_TRUE(now == old || now == fresh) << what << ", " << describe_status(status)
                                              << ": neither the old set nor the new one: " << compare(now, old, fresh)
                                              << "\n" << workflow_cli::slurp(err);
      ASSERT_TRUE(workflow_cli::files_in(tmp).empty()) << what << ": left " << workflow_cli::files_in(tmp).front();
      continue;
    }
    if (finished) {
      ASSERT_TRUE(now == fresh) << what << ": finished, yet the directory holds " << compare(now, old, fresh);
    }
    kills_leaving_temporaries += names(now) != names(old);
    // What a kill leaves in TMPDIR (the scratch directory) is not the output directory's business.
    fs::remove_all(tmp);
    fs::create_directories(tmp);
    const CliRun next = workflow_cli::qbal(with_out(workload.old_args, out), private_tmp);
    ASSERT_EQ(next.exit_code, 0) << what << ", the next run: " << next.err;
    ASSERT_TRUE(read_set(out) == old) << what << ": after the next run the directory holds "
                                      << compare(read_set(out), old, fresh);
  }
  std::cout << fmt::format("{} kills in runs of {:.3f} s: after SIGINT/SIGTERM {} all old, {} all new; {} runs "
                           "finished before their signal; {} SIGKILLs left temporaries that the next run removed\n",
                           kills, duration.count(), left_old, left_new, finished_first, kills_leaving_temporaries);
}

// Pictures when gnuplot is there: then the kills also land while gnuplot draws.
const bool pictures = workflow_cli::on_path("gnuplot");

TEST(KillCli, AKilledMapLeavesTheOldSetOrTheNewOne) {
  kill_repeatedly({leo_map(20, pictures), leo_map(40, pictures)}, 20261216, 50);
}

TEST(KillCli, AKilledBatchLeavesTheOldSetOrTheNewOne) {
  const ScratchDir cases;
  workflow_cli::write(cases / "cases.csv", many_cases(5000));
  kill_repeatedly({{"batch", std::string(QBAL_SOURCE_DIR) + "/problems/cases_example.csv"},
                   {"batch", (cases / "cases.csv").string()}},
                  20261217, 50);
}

}  // namespace
