// qbal batch --optimize and limits --sweep on worker processes: the same files, byte for byte, as
// one process; bad rows stay row errors; a worker killed mid-run ends the job naming the worker,
// the signal and the row (or the sweep's value), and leaves no output file.
#include <gtest/gtest.h>

#include <signal.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <string>
#include <thread>
#include <vector>

#include "cli/farm_cli.hpp"
#include "cli/workflow_cli.hpp"

namespace {

namespace fs = std::filesystem;
using workflow_cli::CliRun;
using workflow_cli::qbal;

class WorkersCli : public ::testing::Test {
 protected:
  workflow_cli::ScratchDir dir_;
};

TEST_F(WorkersCli, TwoAndThreeWorkersWriteTheFilesOfOne) {
  workflow_cli::write(dir_ / "cases.csv", farm_cli::cases_text(200, 12));
  const std::string cases = (dir_ / "cases.csv").string();
  const CliRun one = qbal({"batch", cases, "--optimize", "--out", (dir_ / "w1").string(), "--workers", "1"});
  ASSERT_EQ(one.exit_code, 0) << one.err;
  EXPECT_NE(one.out.find("200 rows: 194 good, 6 bad"), std::string::npos) << one.out;
  const auto reference = farm_cli::outputs(dir_ / "w1");
  EXPECT_GT(reference[0].size(), 50000u);
  for (const char* workers : {"2", "3"}) {
    const fs::path out = dir_ / (std::string("w") + workers);
    const CliRun r = qbal({"batch", cases, "--optimize", "--out", out.string(), "--workers", workers});
    ASSERT_EQ(r.exit_code, 0) << r.err;
    EXPECT_EQ(r.out, one.out.substr(0, one.out.find("wrote ")) + "wrote " + out.string() +
                         one.out.substr(one.out.find(": results.csv")));
    farm_cli::expect_same_outputs(reference, out, std::string("--workers ") + workers);
  }
}

// Each value of a sweep is one optimize() run, handed out as a batch row is.
TEST_F(WorkersCli, ALimitsSweepOnTwoAndThreeWorkersWritesTheFilesOfOne) {
  const std::string problem = std::string(QBAL_SOURCE_DIR) + "/problems/leo_least_peak.toml";
  const auto sweep = [&](const std::string& workers) {
    return qbal({"limits", problem, "--sweep", "e", "--steps", "7", "--no-picture", "--workers", workers, "--out",
                 (dir_ / ("w" + workers)).string()});
  };
  const CliRun one = sweep("1");
  ASSERT_EQ(one.exit_code, 0) << one.err;
  for (const std::string workers : {"2", "3"}) {
    const CliRun r = sweep(workers);
    ASSERT_EQ(r.exit_code, 0) << r.err;
    std::string expected = one.out;  // but for the directory it names
    for (std::size_t at = expected.find((dir_ / "w1").string()); at != std::string::npos;
         at = expected.find((dir_ / "w1").string(), at))
      expected.replace(at, (dir_ / "w1").string().size(), (dir_ / ("w" + workers)).string());
    EXPECT_EQ(r.out, expected) << "--workers " << workers;
    for (const char* name : {"limits_sweep_e.csv", "limits_sweep_e.json"})
      EXPECT_TRUE(workflow_cli::slurp(dir_ / "w1" / name) == workflow_cli::slurp(dir_ / ("w" + workers) / name))
          << name << " differs with --workers " << workers;
  }
}

// The switched charge's search makes each value of this sweep take seconds: the workers are
// still solving when one is killed.
TEST_F(WorkersCli, AKilledWorkerEndsALimitsSweepNamingTheValueAndWritesNothing) {
  const fs::path out = dir_ / "out";
  farm_cli::Started run({QBAL_CLI, "limits", std::string(QBAL_SOURCE_DIR) + "/problems/leo_hold_node_perigee.toml",
                         "--sweep", "e", "--steps", "40", "--workers", "2", "--out", out.string()},
                        {}, dir_.path());
  ASSERT_GT(run.pid(), 0);
  std::vector<pid_t> workers;
  for (int k = 0; k < 300 && workers.size() < 2; ++k) {
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
    workers = farm_cli::children_of(run.pid());
  }
  ASSERT_EQ(workers.size(), 2u);
  // Killed once it has spent a fifth of a second solving: mid-run (forty values of some 70 ms of
  // CPU each, 1.5 s in all on 2 cores), and almost surely mid-value.
  const auto fifth_of_a_second = static_cast<unsigned long long>(::sysconf(_SC_CLK_TCK) / 5);
  for (int k = 0; k < 500 && farm_cli::process_stat(workers[0]).cpu_ticks < fifth_of_a_second; ++k)
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  ASSERT_EQ(::kill(workers[0], SIGKILL), 0);
  const CliRun r = run.wait();
  EXPECT_EQ(r.exit_code, 3) << r.err;
  EXPECT_NE(r.err.find(fmt::format("(pid {}) was killed by signal 9 (Killed) while solving the sweep value e = ",
                                   workers[0])),
            std::string::npos)
      << r.err;
  EXPECT_NE(r.err.find("no output was written"), std::string::npos) << r.err;
  EXPECT_TRUE(workflow_cli::files_in(out).empty()) << "no output and no temporary file is left";
}

TEST_F(WorkersCli, WorkersOnlyWithOptimize) {
  workflow_cli::write(dir_ / "plain.csv", "a_km,e,i_deg,h_deg,g_deg\n7100,0.05,45,40,63\n");
  const CliRun r = qbal({"batch", (dir_ / "plain.csv").string(), "--workers", "2", "--out", (dir_ / "o").string()});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("--workers = given without --optimize is not allowed: only with --optimize"), std::string::npos)
      << r.err;
}

TEST_F(WorkersCli, AKilledWorkerEndsTheRunNamingTheCauseAndWritesNothing) {
  // Enough rows that the run is still solving when the worker is killed (tens of seconds in all).
  workflow_cli::write(dir_ / "cases.csv", farm_cli::cases_text(20000, 3));
  const fs::path out = dir_ / "out";
  farm_cli::Started run({QBAL_CLI, "batch", (dir_ / "cases.csv").string(), "--optimize", "--out", out.string(),
                         "--workers", "2"},
                        {}, dir_.path());
  ASSERT_GT(run.pid(), 0);
  ASSERT_TRUE(farm_cli::wait_for_streaming(out));
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  const auto workers = farm_cli::children_of(run.pid());
  ASSERT_EQ(workers.size(), 2u);
  ASSERT_EQ(::kill(workers[0], SIGKILL), 0);
  const CliRun r = run.wait();
  EXPECT_EQ(r.exit_code, 3) << r.err;
  EXPECT_NE(r.err.find(fmt::format("(pid {}) was killed by signal 9 (Killed) while solving line ", workers[0])),
            std::string::npos)
      << r.err;
  EXPECT_NE(r.err.find("no output was written"), std::string::npos) << r.err;
  EXPECT_TRUE(workflow_cli::files_in(out).empty()) << "no output and no temporary file is left";
}

}  // namespace
