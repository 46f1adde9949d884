#pragma once
// What the mission-designer workflows (qbal map, region, figures) share: the record every output
// carries (law set, polarity, constants, qbal version), element names in user units, and a set of
// output files that are staged first and committed only once all of them, pictures included, are
// ready, so that a failed run leaves no file behind and a finished one leaves only whole files.
#include <array>
#include <filesystem>
#include <functional>
#include <ostream>
#include <map>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <string_view>
#include <vector>

#include "gnuplot.hpp"
#include "interrupt_cleanup.hpp"
#include "qbal/problem.hpp"

namespace qbal::cli {

// "paper (m = +z)" or "earth (m = -z)": every output names the polarity it used.
std::string describe_polarity(DipolePolarity polarity);

// "model: secular; dipole: earth (m = -z); shadow: none; objective: switched:h+g": the law set,
// polarity, shadow model and objective key that every output's numbers depend on, named alike in
// every text, CSV preamble and picture.
std::string describe_model(LawSet law_set, DipolePolarity polarity, ShadowModel shadow, std::string_view objective);
std::string describe_model(const Problem& problem);

// "sun longitude 0 deg" for one date, "sun longitude 0..360 deg" for a window.
std::string describe_window(const SunWindow& window);

// For axis labels: "a (km)", "e", "i (deg)", "h (deg)", "g (deg)".
std::string element_label(Element element);

// The problem's law set, polarity, constants, sun window, objective and limits, the file it came
// from and the qbal version.
nlohmann::json problem_record(const Problem& problem);

// The elements a workflow holds while it varies `varied`, in edge units: {"a_km": 7100, ...}, and
// for people: "a = 7100 km, i = 45 deg, h = 180 deg (midpoint)".
nlohmann::json held_elements_json(const Problem& problem, const std::array<double, element_count>& reference,
                                  const std::vector<Element>& varied);
std::string describe_held_elements(const Problem& problem, const std::array<double, element_count>& reference,
                                   const std::vector<Element>& varied);

// Parses "LO:HI" in the element's edge units (km, deg or none) into an SI range. Throws InputError
// naming `field`.
ElementRange parse_edge_range(std::string_view text, Element element, std::string_view field);

// The range an element is varied over: `range_text` (LO:HI in edge units, flag `range_flag`) when
// given, else the problem's own range, which must then not be fixed (InputError naming
// `key_flag` and the key as typed).
ElementRange varied_range(const Problem& problem, Element element, const std::string& key, std::string_view key_flag,
                          const std::string& range_text, std::string_view range_flag);

// Output files of one run, committed whole or not at all. Text outputs are kept in memory,
// pictures are drawn by gnuplot into a private scratch directory, and a streamed output (too
// large to copy) is written at once to a hidden temporary in the output directory. commit()
// writes the rest to such temporaries too, and only once every one of them is whole renames them
// all into place: a failure before that leaves every earlier file as it was, and an interrupt
// (SIGINT, SIGTERM, SIGHUP) comes before the first rename or after the last. Nothing reaches an
// output's name before commit(); the destructor removes temporaries never committed. The
// constructor removes the temporaries that killed qbal processes left in the directory.
class StagedOutputs {
 public:
  // Throws InputError naming `flag` when `directory` is a file, or cannot be created or written.
  StagedOutputs(std::filesystem::path directory, std::string flag);
  ~StagedOutputs();
  StagedOutputs(const StagedOutputs&) = delete;
  StagedOutputs& operator=(const StagedOutputs&) = delete;

  // A file for gnuplot to read (not an output); returns its path in the scratch directory.
  std::filesystem::path scratch_file(const std::string& name, std::string_view bytes);
  // An output with the given content, written at commit().
  void add(const std::string& name, std::string content);
  // An output written now, by `write`, to its temporary (atomic_file.hpp's failures): one too large
  // to copy into a string (a batch's results.csv, a map's CSV blocks).
  void stream(const std::string& name, const std::function<void(std::ostream&)>& write);
  // The scratch path gnuplot writes picture `name` to; it becomes an output once render() ran.
  std::filesystem::path picture(const std::string& name);
  // Runs a gnuplot script that writes the pictures requested since the last render().
  void render(const std::string& script);
  // Writes every output; returns their paths. Call once.
  std::vector<std::filesystem::path> commit();

  const std::filesystem::path& directory() const { return directory_; }

 private:
  const std::filesystem::path& scratch();

  std::filesystem::path directory_;
  std::filesystem::path scratch_;  // empty until scratch() makes it
  std::map<std::string, std::string> texts_;
  std::vector<std::string> pending_pictures_;
  std::vector<std::string> pictures_;
  struct Staged {
    std::filesystem::path target;
    std::filesystem::path temporary;
    std::unique_ptr<RemoveOnInterrupt> guard;
  };
  std::vector<Staged> staged_;  // written, not yet renamed
  // The scratch directory and its files, until the destructor has removed them.
  std::vector<std::unique_ptr<RemoveOnInterrupt>> interrupt_guards_;
};


}  // namespace qbal::cli
