// Whole files or none (src/cli/atomic_file.hpp): a write goes to a temporary beside its target and
// is renamed over it only once whole; temporaries of killed qbal processes are swept up.
#include "atomic_file.hpp"

#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <filesystem>
#include <stdexcept>
#include <string>
#include <vector>

#include "cli/workflow_cli.hpp"

namespace {

namespace fs = std::filesystem;
using workflow_cli::names_in;
using workflow_cli::slurp;

TEST(AtomicFile, WritesThroughMissingDirectoriesAndReplacesAWholeFile) {
  const workflow_cli::ScratchDir dir;
  const fs::path path = dir / "a/b/out.csv";
  qbal::cli::write_file_atomically(path, "first\n");
  EXPECT_EQ(slurp(path), "first\n");
  qbal::cli::write_file_atomically(path, "second\n");
  EXPECT_EQ(slurp(path), "second\n");
  EXPECT_EQ(names_in(path.parent_path()), std::vector<std::string>{"out.csv"});
}

TEST(AtomicFile, AWriterThatThrowsLeavesTheOldFileAndNoTemporary) {
  const workflow_cli::ScratchDir dir;
  const fs::path path = dir / "out.csv";
  qbal::cli::write_file_atomically(path, "old\n");
  EXPECT_THROW(qbal::cli::write_file_atomically(path,
                                                [](std::ostream& out) {
                                                  out << "half of the new";
                                                  throw std::runtime_error("the writer failed");
                                                }),
               std::runtime_error);
  EXPECT_EQ(slurp(path), "old\n");
  EXPECT_EQ(names_in(dir.path()), std::vector<std::string>{"out.csv"});
}

TEST(AtomicFile, ATemporaryNamesItsTargetAndItsProcess) {
  const workflow_cli::ScratchDir dir;
  const std::string name = qbal::cli::temporary_beside(dir / "map.csv").filename().string();
  EXPECT_TRUE(name.starts_with(".map.csv.tmp-" + std::to_string(::getpid()) + "-")) << name;
}

// A PID that was a process of this host and is no longer (reuse within the test is not expected).
pid_t a_finished_pid() {
  const pid_t child = ::fork();
  if (child == 0) ::_exit(0);
  int status = 0;
  ::waitpid(child, &status, 0);
  return child;
}

TEST(AtomicFile, OnlyTheTemporariesOfFinishedProcessesOfThisHostAreSweptUp) {
  const workflow_cli::ScratchDir dir;
  const std::string mine = qbal::cli::temporary_beside(dir / "mine.csv").filename().string();
  std::string dead = mine;
  dead.replace(dead.find(std::to_string(::getpid())), std::to_string(::getpid()).size(),
               std::to_string(a_finished_pid()));
  dead.replace(0, std::string(".mine.csv").size(), ".dead.csv");
  // `dead` on another host whose name is as long as this one's: only the host tells them apart.
  std::string other_host = dead;
  const std::size_t tag = other_host.rfind('-') + 1;
  const std::string here = other_host.substr(tag);
  std::string there(here.size(), 'q');
  if (there == here) there.assign(here.size(), 'r');
  other_host.replace(tag, here.size(), there);
  const std::string plain = "dead.csv";
  for (const std::string& name : {mine, dead, other_host, plain}) workflow_cli::write(dir / name, "x");
  qbal::cli::remove_stale_temporaries(dir.path());
  std::vector<std::string> kept{mine, other_host, plain};
  std::sort(kept.begin(), kept.end());
  EXPECT_EQ(names_in(dir.path()), kept);
}

}  // namespace
