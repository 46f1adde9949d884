#pragma once
// What every test of the qbal binary shares: running it (or a helper program) without a shell and
// capturing its stdout, stderr and exit status, with changes to the environment or, through bash,
// resource limits; a private scratch directory; and checks of the files qbal writes (CSV rows, PNG
// and SVG headers).
#include <gtest/gtest.h>
#include <fcntl.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <random>
#include <sstream>
#include <string>
#include <vector>

extern char** environ;

namespace workflow_cli {

namespace fs = std::filesystem;

inline std::string slurp(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

inline void write(const fs::path& path, const std::string& text) { std::ofstream(path, std::ios::binary) << text; }

// A fresh directory, removed with everything in it when the test ends.
class ScratchDir {
 public:
  ScratchDir() {
    std::random_device rd;
    path_ = fs::temp_directory_path() / ("qbal_cli_scratch_" + std::to_string(::getpid()) + "_" + std::to_string(rd()));
    fs::create_directories(path_);
  }
  ~ScratchDir() {
    std::error_code ec;
    fs::remove_all(path_, ec);
  }
  ScratchDir(const ScratchDir&) = delete;
  ScratchDir& operator=(const ScratchDir&) = delete;
  const fs::path& path() const { return path_; }
  fs::path operator/(const std::string& name) const { return path_ / name; }

 private:
  fs::path path_;
};

struct CliRun {
  int exit_code = -1;
  std::string out, err;
};

// Variables a child gets on top of (or instead of) the ones this test inherited.
using EnvChanges = std::map<std::string, std::string>;

// PATH with `dir` searched first (to substitute a gnuplot).
inline EnvChanges path_first(const fs::path& dir) {
  std::string value = dir.string();
  if (const char* path = std::getenv("PATH"); path != nullptr) value.append(":").append(path);
  return {{"PATH", value}};
}

// Starts `argv` (argv[0] looked up on PATH when it has no '/') with stdout and stderr into the
// given files; the child's pid, or -1 when it could not start.
inline pid_t spawn(const std::vector<std::string>& argv, const EnvChanges& env, const fs::path& out_path,
                   const fs::path& err_path) {
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_addopen(&actions, 1, out_path.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0600);
  posix_spawn_file_actions_addopen(&actions, 2, err_path.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0600);
  std::vector<std::string> storage = argv;
  std::vector<char*> child_argv;
  for (auto& s : storage) child_argv.push_back(s.data());
  child_argv.push_back(nullptr);
  std::vector<std::string> env_storage;
  for (char** e = environ; *e != nullptr; ++e) {
    const std::string entry(*e);
    if (!env.contains(entry.substr(0, entry.find('=')))) env_storage.push_back(entry);
  }
  for (const auto& [name, value] : env) env_storage.push_back(std::string(name).append("=").append(value));
  std::vector<char*> envp;
  for (auto& s : env_storage) envp.push_back(s.data());
  envp.push_back(nullptr);
  pid_t pid = 0;
  const int started = posix_spawnp(&pid, child_argv[0], &actions, nullptr, child_argv.data(), envp.data());
  posix_spawn_file_actions_destroy(&actions);
  return started == 0 ? pid : -1;
}

// Runs `argv` as spawn() starts it, stdout and stderr captured through temporary files; exit_code
// is -1 when it could not start or did not exit normally.
inline CliRun run(const std::vector<std::string>& argv, const EnvChanges& env = {}) {
  static int counter = 0;
  const fs::path dir = fs::temp_directory_path();
  const std::string stem = "qbal_cli_test_" + std::to_string(::getpid()) + "_" + std::to_string(counter++);
  const fs::path out_path = dir / (stem + ".out"), err_path = dir / (stem + ".err");
  CliRun result;
  if (const pid_t pid = spawn(argv, env, out_path, err_path); pid > 0) {
    int status = 0;
    ::waitpid(pid, &status, 0);
    result.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  }
  result.out = slurp(out_path);
  result.err = slurp(err_path);
  fs::remove(out_path);
  fs::remove(err_path);
  return result;
}

// `text` with every run of spaces and line breaks as one space: --help reflows its descriptions to
// the terminal's width, so a phrase may wrap anywhere in it.
inline std::string one_line(const std::string& text) {
  std::string out;
  for (const char c : text) {
    const bool blank = c == ' ' || c == '\n';
    if (blank && (out.empty() || out.back() == ' ')) continue;
    out += blank ? ' ' : c;
  }
  return out;
}

// Runs the qbal under test with `args`.
inline CliRun qbal(const std::vector<std::string>& args, const EnvChanges& env = {}) {
  std::vector<std::string> argv{QBAL_CLI};
  argv.insert(argv.end(), args.begin(), args.end());
  return run(argv, env);
}

// Runs qbal with `args` after the bash commands `setup` (e.g. "ulimit -f 256"), for what only a
// shell sets on the process it then becomes: resource limits and ignored signals.
inline CliRun qbal_after(const std::string& setup, const std::vector<std::string>& args) {
  std::vector<std::string> argv{"bash", "-c", setup + "; exec \"$0\" \"$@\"", QBAL_CLI};
  argv.insert(argv.end(), args.begin(), args.end());
  return run(argv);
}

// Whether `program` can be run from PATH (optional tools such as gnuplot and chromium).
inline bool on_path(const std::string& program) { return run({"sh", "-c", "command -v \"$0\"", program}).exit_code == 0; }

// A directory holding an executable `gnuplot` that fails the way a broken installation would.
inline void make_failing_gnuplot(const fs::path& dir) {
  fs::create_directories(dir);
  write(dir / "gnuplot", "#!/bin/sh\necho 'simulated gnuplot failure' >&2\nexit 1\n");
  fs::permissions(dir / "gnuplot", fs::perms::owner_all);
}

// Where `name` stands in a CSV header; a test failure when it is missing.
inline std::size_t column_index(const std::vector<std::string>& header, const std::string& name) {
  for (std::size_t k = 0; k < header.size(); ++k)
    if (header[k] == name) return k;
  ADD_FAILURE() << "no column " << name;
  return 0;
}

// A CSV as written by qbal: '#' lines skipped, the first other line is the header.
struct Csv {
  std::vector<std::string> columns;
  std::vector<std::vector<std::string>> rows;
  std::size_t column(const std::string& name) const { return column_index(columns, name); }
};

inline std::vector<std::string> split(const std::string& line) {
  std::vector<std::string> out;
  std::string cell;
  std::istringstream in(line);
  while (std::getline(in, cell, ',')) out.push_back(cell);
  if (!line.empty() && line.back() == ',') out.push_back("");
  return out;
}

inline Csv read_csv(const fs::path& path) {
  Csv csv;
  std::istringstream in(slurp(path));
  std::string line;
  while (std::getline(in, line)) {
    if (line.empty() || line[0] == '#') continue;
    if (csv.columns.empty()) csv.columns = split(line);
    else csv.rows.push_back(split(line));
  }
  return csv;
}

// A charge profile's CSV (qbal eval --profile, qbal figures' hold_profile), checked as it is read:
// M ascending from 0 to 360 deg, every 0.5 deg of it there, q = +-peak on every row, and q flipping
// only across a switch, written as two rows at one M.
struct ProfileCsv {
  Csv csv;
  double peak_C_kg = 0;
  std::vector<double> switches_deg;
};

inline ProfileCsv read_profile_csv(const fs::path& path) {
  ProfileCsv p;
  p.csv = read_csv(path);
  const auto& rows = p.csv.rows;
  if (rows.empty()) {
    ADD_FAILURE() << path << " has no rows";
    return p;
  }
  EXPECT_EQ(p.csv.columns.at(0), "M_deg");
  EXPECT_EQ(p.csv.columns.at(1), "q_C_kg");
  EXPECT_EQ(std::stod(rows.front()[0]), 0.0);
  EXPECT_EQ(std::stod(rows.back()[0]), 360.0);
  p.peak_C_kg = std::abs(std::stod(rows[0][1]));
  const std::string text = slurp(path);
  const std::string peak_label = "# peak |q| = t* = ";
  const std::size_t peak_at = text.find(peak_label);
  if (peak_at == std::string::npos) ADD_FAILURE() << path << ": no \"" << peak_label << "\" in the preamble";
  else EXPECT_EQ(std::stod(text.substr(peak_at + peak_label.size())), p.peak_C_kg) << path;
  std::vector<double> grid;  // the rows at multiples of 0.5 deg, each once (a switch there stands for it)
  for (std::size_t k = 0; k < rows.size(); ++k) {
    const double m = std::stod(rows[k][0]), q = std::stod(rows[k][1]);
    EXPECT_EQ(std::abs(q), p.peak_C_kg) << path << " row " << k;
    if (std::fmod(m, 0.5) == 0.0 && (grid.empty() || grid.back() != m)) grid.push_back(m);
    if (k == 0) continue;
    const double m_before = std::stod(rows[k - 1][0]), q_before = std::stod(rows[k - 1][1]);
    EXPECT_LE(m_before, m) << path << " row " << k;
    if (q != q_before) {
      EXPECT_EQ(m, m_before) << path << ": q flips between rows " << k - 1 << " and " << k << ", not at one M";
      p.switches_deg.push_back(m);
    }
  }
  EXPECT_EQ(grid.size(), 721u) << path;
  for (std::size_t k = 0; k < grid.size(); ++k) EXPECT_EQ(grid[k], 0.5 * static_cast<double>(k)) << path;
  return p;
}

// The time average over one orbit (uniform in M) of q times the column `gamma` of a profile's
// CSV: the drift that the history drives in that element. Trapezoids, exact across a switch's pair.
inline double time_average_of_q_times(const ProfileCsv& p, const std::string& gamma) {
  const std::size_t column = p.csv.column(gamma);
  double integral = 0;
  for (std::size_t k = 1; k < p.csv.rows.size(); ++k) {
    const auto& a = p.csv.rows[k - 1];
    const auto& b = p.csv.rows[k];
    integral += 0.5 * (std::stod(b[0]) - std::stod(a[0])) *
                (std::stod(a[1]) * std::stod(a[column]) + std::stod(b[1]) * std::stod(b[column]));
  }
  return integral / 360.0;
}

// Width and height from a PNG's IHDR chunk, after checking the signature; {0, 0} when not a PNG.
inline std::pair<std::uint32_t, std::uint32_t> png_size(const fs::path& path) {
  const std::string bytes = slurp(path);
  const std::string signature = "\x89PNG\r\n\x1a\n";
  if (bytes.size() < 24 || bytes.compare(0, 8, signature) != 0 || bytes.compare(12, 4, "IHDR") != 0) return {0, 0};
  const auto be32 = [&](std::size_t at) {
    std::uint32_t v = 0;
    for (std::size_t k = 0; k < 4; ++k) v = (v << 8) | static_cast<unsigned char>(bytes[at + k]);
    return v;
  };
  return {be32(16), be32(20)};
}

// Occurrences of `needle` in `text`.
inline std::size_t count_of(const std::string& text, const std::string& needle) {
  std::size_t n = 0;
  for (auto at = text.find(needle); at != std::string::npos; at = text.find(needle, at + 1)) ++n;
  return n;
}

// The integer value of attribute `name` in the tag that starts at `tag`; -1 when absent.
inline int attribute(const std::string& text, std::size_t tag, const std::string& name) {
  const auto close = text.find('>', tag);
  const auto at = text.find(" " + name + "=\"", tag);
  if (at == std::string::npos || at > close) return -1;
  return std::stoi(text.substr(at + name.size() + 3));
}

// Checks an SVG: an XML declaration, one <svg> root with the expected size, closed at the end, and
// as many closing </g> as opening <g> elements. (No std::regex: GCC 12 warns inside it under ASan.)
inline void expect_svg(const fs::path& path, int width, int height) {
  const std::string text = slurp(path);
  ASSERT_EQ(text.rfind("<?xml", 0), 0u) << path;
  const auto root = text.find("<svg");
  ASSERT_NE(root, std::string::npos) << path;
  EXPECT_EQ(count_of(text, "<svg"), 1u) << path;
  std::string tag = text.substr(root, text.find('>', root) - root);
  std::replace(tag.begin(), tag.end(), '\n', ' ');
  EXPECT_EQ(attribute(tag, 0, "width"), width) << path;
  EXPECT_EQ(attribute(tag, 0, "height"), height) << path;
  const auto end = text.find_last_not_of(" \n\r\t");
  ASSERT_NE(end, std::string::npos);
  EXPECT_EQ(text.substr(0, end + 1).substr(text.rfind("</")), "</svg>") << path;
  EXPECT_EQ(count_of(text, "<g ") + count_of(text, "<g>") + count_of(text, "<g\n"), count_of(text, "</g>")) << path;
}

// The names in `dir` (not below it), sorted.
inline std::vector<std::string> names_in(const fs::path& dir) {
  std::vector<std::string> names;
  for (const auto& entry : fs::directory_iterator(dir)) names.push_back(entry.path().filename().string());
  std::sort(names.begin(), names.end());
  return names;
}

inline std::vector<fs::path> files_in(const fs::path& dir) {
  std::vector<fs::path> out;
  if (fs::exists(dir))
    for (const auto& entry : fs::recursive_directory_iterator(dir)) out.push_back(entry.path());
  return out;
}

}  // namespace workflow_cli
