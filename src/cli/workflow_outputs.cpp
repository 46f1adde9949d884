#include "workflow_outputs.hpp"

#include <algorithm>
#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <fmt/format.h>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <unistd.h>

#include "atomic_file.hpp"
#include "gnuplot.hpp"
#include "interrupt_cleanup.hpp"
#include "output.hpp"
#include "qbal/errors.hpp"
#include "qbal/number_text.hpp"

namespace qbal::cli {

namespace fs = std::filesystem;

std::string describe_polarity(DipolePolarity polarity) {
  return fmt::format("{} (m = {}z)", to_string(polarity), polarity == DipolePolarity::paper ? "+" : "-");
}

std::string describe_model(LawSet law_set, DipolePolarity polarity, ShadowModel shadow, std::string_view objective) {
  return fmt::format("model: {}; dipole: {}; shadow: {}; objective: {}", to_string(law_set), describe_polarity(polarity),
                     to_string(shadow), objective);
}

std::string describe_model(const Problem& problem) {
  return describe_model(problem.law_set, problem.env.dipole, problem.shadow, objective_key(problem.objective));
}

std::string describe_window(const SunWindow& window) {
  const double lo = degrees_shown(window.lo_rad), hi = degrees_shown(window.hi_rad);
  return window.lo_rad == window.hi_rad ? fmt::format("sun longitude {} deg", lo)
                                        : fmt::format("sun longitude {}..{} deg", lo, hi);
}

namespace {
std::string with_unit(Element element, double value_si) {
  const ElementInfo& n = element_info(element);
  const double shown = n.to_user(value_si);
  return n.unit.empty() ? fmt::format("{} = {:.6g}", n.symbol, shown) : fmt::format("{} = {:.6g} {}", n.symbol, shown, n.unit);
}

bool is_varied(Element element, const std::vector<Element>& varied) {
  return std::find(varied.begin(), varied.end(), element) != varied.end();
}
}  // namespace

std::string element_label(Element element) {
  const ElementInfo& n = element_info(element);
  return n.unit.empty() ? std::string(n.symbol) : fmt::format("{} ({})", n.symbol, n.unit);
}

nlohmann::json problem_record(const Problem& problem) {
  return {{"qbal_version", QBAL_VERSION},
          {"problem", {{"file", problem.source}, {"name", problem.name}}},
          {"model", to_string(problem.law_set)},
          {"dipole", to_string(problem.env.dipole)},
          {"dipole_moment", problem.env.dipole == DipolePolarity::paper ? "+z" : "-z"},
          {"environment", environment_json(problem.env)},
          {"sun_longitude_deg", {degrees_shown(problem.window.lo_rad), degrees_shown(problem.window.hi_rad)}},
          {"objective", objective_key(problem.objective)},
          {"objective_description", describe(problem.objective)},
          {"shadow", to_string(problem.shadow)},
          {"q_max_C_kg", problem.constraints.q_max_C_kg},
          {"perigee_altitude_min_km", units::m_to_km(problem.constraints.perigee_altitude_min_m)}};
}

nlohmann::json held_elements_json(const Problem& problem, const std::array<double, element_count>& reference,
                                  const std::vector<Element>& varied) {
  nlohmann::json held = nlohmann::json::object();
  for (std::size_t k = 0; k < element_count; ++k) {
    const auto element = static_cast<Element>(k);
    if (is_varied(element, varied)) continue;
    held[std::string(element_key(element))] = {{"value", edge_units_shown(element, reference[k])},
                                               {"free_in_problem", !problem.range(element).fixed()}};
  }
  return held;
}

std::string describe_held_elements(const Problem& problem, const std::array<double, element_count>& reference,
                                   const std::vector<Element>& varied) {
  std::string text;
  for (std::size_t k = 0; k < element_count; ++k) {
    const auto element = static_cast<Element>(k);
    if (is_varied(element, varied)) continue;
    text += fmt::format("{}{}{}", text.empty() ? "" : ", ", with_unit(element, reference[k]),
                        problem.range(element).fixed() ? "" : " (midpoint)");
  }
  return text;
}

ElementRange parse_edge_range(std::string_view text, Element element, std::string_view field) {
  if (const auto range = parse_number_range(text))
    return {from_edge_units(element, range->first), from_edge_units(element, range->second)};
  const std::string unit(element_info(element).unit);
  throw InputError(std::string(field), std::string(text),
                   fmt::format("a range LO:HI of {}{}, e.g. {}", element_key(element), unit.empty() ? "" : " in " + unit,
                               element == Element::a   ? "6878:7378"
                               : element == Element::e ? "0.01:0.1"
                                                       : "0:90"));
}

ElementRange varied_range(const Problem& problem, Element element, const std::string& key, std::string_view key_flag,
                          const std::string& range_text, std::string_view range_flag) {
  if (!range_text.empty()) return parse_edge_range(range_text, element, range_flag);
  const ElementRange& range = problem.range(element);
  if (range.fixed())
    throw InputError(std::string(key_flag), key,
                     fmt::format("an element that ranges in the problem, or a range given with {} LO:HI ({} is fixed "
                                 "at {:.6g} in {})",
                                 range_flag, key, to_edge_units(element, range.lo), problem.source));
  return range;
}

namespace {
// The nearest existing ancestor of `path` must be a writable directory for `path` to be creatable.
void check_output_directory(const fs::path& directory, const std::string& flag) {
  const std::string shown = directory.string();
  std::error_code ec;
  if (fs::exists(directory, ec) && !fs::is_directory(directory, ec))
    throw InputError(flag, shown, "a directory to write into (this path is a file)");
  fs::path existing = fs::absolute(directory, ec);
  while (!fs::exists(existing, ec) && existing.has_parent_path() && existing != existing.parent_path())
    existing = existing.parent_path();
  if (!fs::is_directory(existing, ec))
    throw InputError(flag, shown, fmt::format("a directory that can be created ({} is not a directory)", existing.string()));
  if (::access(existing.c_str(), W_OK | X_OK) != 0)
    throw InputError(flag, shown, fmt::format("a writable directory ({} is not writable)", existing.string()));
}

fs::path make_scratch_directory() {
  // TMPDIR is input too: a missing or unwritable one is named, with what would do instead.
  const auto refuse = [](const std::string& why) {
    const char* tmpdir = std::getenv("TMPDIR");
    return InputError("TMPDIR", tmpdir != nullptr ? tmpdir : "(unset: /tmp)",
                      fmt::format("a writable directory for the pictures' scratch files ({}; a run that draws no picture needs none)",
                                  why));
  };
  std::error_code ec;
  const fs::path base = fs::temp_directory_path(ec);
  if (ec) throw refuse(ec.message());
  std::string pattern = (base / "qbal-outputs-XXXXXX").string();
  if (::mkdtemp(pattern.data()) == nullptr) throw refuse(std::strerror(errno));
  return pattern;
}
}  // namespace

StagedOutputs::StagedOutputs(fs::path directory, std::string flag) : directory_(std::move(directory)) {
  check_output_directory(directory_, flag);
  remove_stale_temporaries(directory_);
}

StagedOutputs::~StagedOutputs() {
  std::error_code ec;
  for (const Staged& s : staged_) fs::remove(s.temporary, ec);
  if (!scratch_.empty()) fs::remove_all(scratch_, ec);
}

// Made when a picture or a scratch file first needs it: a run without pictures (map --no-picture)
// needs no TMPDIR at all.
const fs::path& StagedOutputs::scratch() {
  if (scratch_.empty()) {
    // An interrupt waits until the directory is registered for removal: between mkdtemp and the
    // registration it left the directory behind (seen under ASan, whose slower run widens the gap).
    const CommitSection registering;
    scratch_ = make_scratch_directory();
    interrupt_guards_.push_back(std::make_unique<RemoveOnInterrupt>(scratch_));
  }
  return scratch_;
}

void StagedOutputs::stream(const std::string& name, const std::function<void(std::ostream&)>& write) {
  const fs::path target = directory_ / name;
  Staged staged{target, temporary_beside(target), nullptr};
  staged.guard = std::make_unique<RemoveOnInterrupt>(staged.temporary);
  write_temporary(staged.temporary, target, write);
  staged_.push_back(std::move(staged));
}

fs::path StagedOutputs::scratch_file(const std::string& name, std::string_view bytes) {
  const fs::path path = scratch() / name;
  interrupt_guards_.push_back(std::make_unique<RemoveOnInterrupt>(path));
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
  out.flush();
  if (!out) throw std::runtime_error(fmt::format("cannot write scratch file {}", path.string()));
  return path;
}

void StagedOutputs::add(const std::string& name, std::string content) { texts_[name] = std::move(content); }

fs::path StagedOutputs::picture(const std::string& name) {
  pending_pictures_.push_back(name);
  interrupt_guards_.push_back(std::make_unique<RemoveOnInterrupt>(scratch() / name));
  return scratch_ / name;
}

void StagedOutputs::render(const std::string& script) {
  std::vector<fs::path> expected;
  for (const auto& name : pending_pictures_) expected.push_back(scratch_ / name);
  run_gnuplot(script, expected);
  pictures_.insert(pictures_.end(), pending_pictures_.begin(), pending_pictures_.end());
  pending_pictures_.clear();
}

std::vector<fs::path> StagedOutputs::commit() {
  if (!pending_pictures_.empty()) throw InternalError("StagedOutputs::commit with pictures that were never rendered");
  for (const auto& [name, content] : texts_)
    stream(name, [&content](std::ostream& out) { out.write(content.data(), static_cast<std::streamsize>(content.size())); });
  for (const auto& name : pictures_) {
    std::ifstream in(scratch_ / name, std::ios::binary);
    if (!in) throw std::runtime_error(fmt::format("cannot read rendered picture {}", (scratch_ / name).string()));
    stream(name, [&in](std::ostream& out) { out << in.rdbuf(); });
  }
  // Every output is whole beside its name; refuse before the first rename what a rename would.
  std::error_code ec;
  for (const Staged& s : staged_)
    if (fs::is_directory(s.target, ec))
      throw std::runtime_error(fmt::format("cannot replace {}: it is a directory", s.target.string()));
  // An interrupt waits for the last rename, and then finds no temporary of this set registered.
  const CommitSection section;
  std::vector<fs::path> written;
  for (Staged& s : staged_) {
    fs::rename(s.temporary, s.target);
    written.push_back(s.target);
  }
  staged_.clear();
  return written;
}

}  // namespace qbal::cli
