// The `qbal limits` contract: exit codes, the files written (whole, or not at all), their content
// and the pictures' format and size.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>
#include <string>
#include <vector>

namespace {

namespace fs = std::filesystem;

const std::string problems = std::string(QBAL_SOURCE_DIR) + "/problems/";

struct Outcome {
  int status = -1;
  std::string out;
  std::string err;
};

std::string read_file(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

class LimitsCli : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           ("qbal-limits-cli-" + std::to_string(::getpid()) + "-" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }

  // Runs qbal with `args` (and `env` before it, e.g. "PATH=/nowhere").
  Outcome qbal(const std::string& args, const std::string& env = "") const {
    const fs::path out = dir_ / "stdout.txt", err = dir_ / "stderr.txt";
    const std::string command = (env.empty() ? "" : "env " + env + " ") + std::string(QBAL_CLI) + " " + args + " >" +
                                out.string() + " 2>" + err.string();
    const int raw = std::system(command.c_str());
    Outcome r;
    r.status = WIFEXITED(raw) ? WEXITSTATUS(raw) : -1;
    r.out = read_file(out);
    r.err = read_file(err);
    fs::remove(out);
    fs::remove(err);
    return r;
  }

  static std::set<std::string> names_in(const fs::path& dir) {
    std::set<std::string> names;
    if (!fs::exists(dir)) return names;
    for (const auto& entry : fs::directory_iterator(dir)) names.insert(entry.path().filename().string());
    return names;
  }

  fs::path dir_;
};

bool gnuplot_available() { return std::system("command -v gnuplot >/dev/null 2>&1") == 0; }

// The data lines of a CSV (no '#' comments), the header first.
std::vector<std::vector<std::string>> csv_rows(const std::string& text) {
  std::vector<std::vector<std::string>> rows;
  std::istringstream in(text);
  for (std::string line; std::getline(in, line);) {
    if (line.empty() || line[0] == '#') continue;
    std::vector<std::string> fields;
    std::string field;
    bool quoted = false;
    for (const char c : line) {
      if (c == '"') quoted = !quoted;
      else if (c == ',' && !quoted) {
        fields.push_back(field);
        field.clear();
      } else field += c;
    }
    fields.push_back(field);
    rows.push_back(fields);
  }
  return rows;
}

std::size_t column(const std::vector<std::string>& header, const std::string& name) {
  for (std::size_t k = 0; k < header.size(); ++k)
    if (header[k] == name) return k;
  ADD_FAILURE() << "no column " << name;
  return 0;
}

std::uint32_t big_endian(const std::string& bytes, std::size_t at) {
  std::uint32_t v = 0;
  for (std::size_t k = 0; k < 4; ++k) v = (v << 8) | static_cast<unsigned char>(bytes[at + k]);
  return v;
}

// A PNG: its signature, an IHDR chunk first with the expected size, and an IEND chunk last.
void expect_png(const fs::path& path, std::uint32_t width, std::uint32_t height) {
  const std::string png = read_file(path);
  ASSERT_GT(png.size(), 33u) << path;
  EXPECT_EQ(png.substr(0, 8), std::string("\x89PNG\r\n\x1a\n", 8)) << path;
  EXPECT_EQ(png.substr(12, 4), "IHDR") << path;
  EXPECT_EQ(big_endian(png, 16), width) << path;
  EXPECT_EQ(big_endian(png, 20), height) << path;
  EXPECT_EQ(png.substr(png.size() - 8, 4), "IEND") << path;
}

void expect_svg(const fs::path& path, int width, int height) {
  const std::string svg = read_file(path);
  EXPECT_NE(svg.find("<svg"), std::string::npos) << path;
  EXPECT_NE(svg.find("width=\"" + std::to_string(width) + "\" height=\"" + std::to_string(height) + "\""), std::string::npos)
      << path;
  EXPECT_NE(svg.rfind("</svg>"), std::string::npos) << path;
}

TEST_F(LimitsCli, ChargeLimitStudyWritesCsvJsonAndPictures) {
  if (!gnuplot_available()) GTEST_SKIP() << "gnuplot is not installed";
  const fs::path out = dir_ / "out";
  const Outcome r = qbal("limits " + problems + "leo_least_peak.toml --q-max 1e-5:0.1 --steps 12 --log --samples 3000 --out " +
                     out.string());
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_EQ(names_in(out), (std::set<std::string>{"limits_q_max.csv", "limits_q_max.json", "limits_q_max.png",
                                                  "limits_q_max.svg"}));
  EXPECT_NE(r.out.find("one optimize() run serves every q_max"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("Clopper-Pearson"), std::string::npos) << r.out;

  const std::string csv = read_file(out / "limits_q_max.csv");
  for (const char* recorded : {"qbal ", "model: secular", "dipole: earth (m = -z)", "R_c = 9.2e-05 m/s^2",
                               "seed 1", "mt19937_64", "Clopper-Pearson", "one optimize() run"})
    EXPECT_NE(csv.find(recorded), std::string::npos) << recorded;
  const auto rows = csv_rows(csv);
  ASSERT_EQ(rows.size(), 13u);
  const auto& header = rows[0];
  const std::size_t q = column(header, "q_max_C_kg"), feasible = column(header, "feasible"),
                    role = column(header, "q_max_role"), least = column(header, "least_peak_C_kg"),
                    fraction = column(header, "feasible_fraction"), lo = column(header, "fraction_ci95_lo"),
                    hi = column(header, "fraction_ci95_hi"), active = column(header, "active_constraints");
  EXPECT_EQ(std::stod(rows[1][q]), 1e-5);
  EXPECT_EQ(std::stod(rows[12][q]), 0.1);
  double previous = 0.0;
  for (std::size_t k = 1; k < rows.size(); ++k) {
    const double q_max = std::stod(rows[k][q]);
    const bool above = q_max >= std::stod(rows[k][least]);
    EXPECT_EQ(rows[k][feasible], above ? "1" : "0") << q_max;
    EXPECT_EQ(rows[k][role], above ? "slack" : "blocks") << q_max;
    EXPECT_EQ(rows[k][active].find("q_max") != std::string::npos, !above) << rows[k][active];
    const double f = std::stod(rows[k][fraction]);
    EXPECT_GE(f, previous);
    EXPECT_LE(std::stod(rows[k][lo]), f);
    EXPECT_GE(std::stod(rows[k][hi]), f);
    if (!above) {
      EXPECT_EQ(f, 0.0);
    }
    previous = f;
  }
  EXPECT_GT(previous, 0.0);

  const auto record = nlohmann::json::parse(read_file(out / "limits_q_max.json"));
  EXPECT_EQ(record["command"], "limits");
  EXPECT_EQ(record["model"], "secular");
  EXPECT_EQ(record["dipole"], "earth");
  EXPECT_TRUE(record.contains("qbal_version"));
  EXPECT_DOUBLE_EQ(record["environment"]["srp_accel_m_s2"].get<double>(), 9.2e-5);
  EXPECT_EQ(record["method"]["seed"], 1);
  EXPECT_EQ(record["method"]["samples"], 3000);
  EXPECT_EQ(record["points"].size(), 12u);
  EXPECT_FALSE(record["sample"]["sample_beats_optimum"].get<bool>());
  EXPECT_FALSE(record.contains("q_max_C_kg"));  // replaced by the sweep
  expect_png(out / "limits_q_max.png", 1350, 950);
  expect_svg(out / "limits_q_max.svg", 1350, 950);
}

TEST_F(LimitsCli, SameSeedSameFilesOtherSeedOtherSample) {
  const std::string base = "limits " + problems + "inclination_free.toml --q-max 1e-4:0.1 --steps 6 --log --samples 2000 "
                           "--no-picture --out ";
  ASSERT_EQ(qbal(base + (dir_ / "a").string() + " --seed 5").status, 0);
  ASSERT_EQ(qbal(base + (dir_ / "b").string() + " --seed 5").status, 0);
  ASSERT_EQ(qbal(base + (dir_ / "c").string() + " --seed 6").status, 0);
  for (const char* name : {"limits_q_max.csv", "limits_q_max.json"})
    EXPECT_EQ(read_file(dir_ / "a" / name), read_file(dir_ / "b" / name)) << name;
  EXPECT_NE(read_file(dir_ / "a" / "limits_q_max.csv"), read_file(dir_ / "c" / "limits_q_max.csv"));
  EXPECT_EQ(nlohmann::json::parse(read_file(dir_ / "c" / "limits_q_max.json"))["method"]["seed"], 6);
}

TEST_F(LimitsCli, JsonFlagPrintsTheRecordThatWasWritten) {
  const fs::path out = dir_ / "out";
  const Outcome r = qbal("limits " + problems + "leo_paper.toml --q-max 1e-9:1e-3 --steps 3 --samples 100 --no-picture --json --out " +
                     out.string());
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_EQ(nlohmann::json::parse(r.out), nlohmann::json::parse(read_file(out / "limits_q_max.json")));
}

TEST_F(LimitsCli, ElementSweepTracesTheLeastPeak) {
  if (!gnuplot_available()) GTEST_SKIP() << "gnuplot is not installed";
  const fs::path out = dir_ / "out";
  const Outcome r = qbal("limits " + problems + "leo_least_peak.toml --sweep a_km --range 6600:42164 --steps 6 --log --out " +
                     out.string());
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_EQ(names_in(out), (std::set<std::string>{"limits_sweep_a_km.csv", "limits_sweep_a_km.json",
                                                  "limits_sweep_a_km.png", "limits_sweep_a_km.svg"}));
  const auto rows = csv_rows(read_file(out / "limits_sweep_a_km.csv"));
  ASSERT_EQ(rows.size(), 7u);
  const auto& header = rows[0];
  const std::size_t a = column(header, "a_km"), least = column(header, "least_peak_C_kg"),
                    feasible = column(header, "feasible"), status = column(header, "status"),
                    orbit_a = column(header, "orbit_a_km");
  EXPECT_EQ(std::stod(rows[1][a]), 6600.0);
  EXPECT_EQ(std::stod(rows[6][a]), 42164.0);
  // At 6600 km no orbit of the box reaches the 300 km perigee floor; at GSO the charge is far above 0.03 C/kg.
  EXPECT_EQ(rows[1][status], "refused");
  EXPECT_TRUE(rows[1][least].empty());
  EXPECT_EQ(rows[6][feasible], "0");
  EXPECT_GT(std::stod(rows[6][least]), 0.03);
  for (std::size_t k = 2; k < rows.size(); ++k) EXPECT_NEAR(std::stod(rows[k][orbit_a]), std::stod(rows[k][a]), 1e-6);
  const auto record = nlohmann::json::parse(read_file(out / "limits_sweep_a_km.json"));
  EXPECT_EQ(record["study"], "sweep");
  EXPECT_EQ(record["sweep"]["element"], "a_km");
  EXPECT_EQ(record["sweep"]["spacing"], "log");
  EXPECT_EQ(record["points"].size(), 6u);
  expect_png(out / "limits_sweep_a_km.png", 1100, 800);
  expect_svg(out / "limits_sweep_a_km.svg", 1100, 800);
}

TEST_F(LimitsCli, BadInputExitsWithTwoAndWritesNothing) {
  const std::string file = problems + "leo_least_peak.toml";
  const std::vector<std::pair<std::string, std::string>> cases{
      {"--q-max 0:0.1", "--q-max"},
      {"--q-max=-1e-3:0.1", "--q-max"},
      {"--q-max 0.1:0.01", "--q-max"},
      {"--q-max 0.1:0.1", "--q-max"},
      {"--q-max 1e-5", "--q-max"},
      {"--q-max 1e-5:0.1 --steps 1", "--steps"},
      {"--q-max 1e-5:0.1 --samples 0", "--samples"},
      {"--sweep w_deg", "--sweep"},
      {"--sweep i_deg", "--sweep"},  // fixed in the problem, no --range
      {"--sweep e --range 0.2:0.1", "--range"},
      {"--sweep e --range 0.1:1.5", "--range"},
      {"--sweep e --steps 1", "--steps"},
      {"--sweep a_km --range 6000:6500", "--sweep"},  // no orbit reaches the perigee floor anywhere
      {"--q-max 1e-5:0.1 --sweep e", "--sweep"},
      {"", "--q-max"},
      {"--q-max 1e-5:0.1 --pipeline NOPE", "--pipeline"},
  };
  for (const auto& [args, flag] : cases) {
    const fs::path out = dir_ / "out";
    const Outcome r = qbal("limits " + file + " " + args + " --out " + out.string());
    EXPECT_EQ(r.status, 2) << args << ": " << r.err;
    EXPECT_NE(r.err.find(flag), std::string::npos) << args << ": " << r.err;
    EXPECT_TRUE(r.out.empty()) << args << ": " << r.out;
    EXPECT_TRUE(names_in(out).empty()) << args;
  }
  EXPECT_EQ(qbal("limits " + (dir_ / "missing.toml").string() + " --q-max 1e-5:0.1").status, 2);
}

TEST_F(LimitsCli, AFailedPictureLeavesThePreviousFilesWhole) {
  // Without gnuplot on PATH the picture fails (exit 3) after the CSV and JSON are ready: none of
  // them may reach the output directory, and what was there stays as it was.
  const fs::path out = dir_ / "out";
  fs::create_directories(out);
  { std::ofstream(out / "limits_q_max.csv") << "previous\n"; }
  const Outcome r = qbal("limits " + problems + "leo_paper.toml --q-max 1e-9:1e-3 --steps 3 --samples 100 --out " + out.string(),
                     "PATH=" + (dir_ / "nowhere").string());
  EXPECT_EQ(r.status, 3) << r.err;
  EXPECT_NE(r.err.find("gnuplot"), std::string::npos) << r.err;
  EXPECT_EQ(names_in(out), (std::set<std::string>{"limits_q_max.csv"}));
  EXPECT_EQ(read_file(out / "limits_q_max.csv"), "previous\n");
  // And a run that succeeds replaces it whole.
  ASSERT_EQ(qbal("limits " + problems + "leo_paper.toml --q-max 1e-9:1e-3 --steps 3 --samples 100 --no-picture --out " +
                 out.string())
                .status,
            0);
  EXPECT_EQ(names_in(out), (std::set<std::string>{"limits_q_max.csv", "limits_q_max.json"}));
  EXPECT_EQ(csv_rows(read_file(out / "limits_q_max.csv")).size(), 4u);
}

}  // namespace
