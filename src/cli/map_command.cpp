// qbal map: the exact peak charges of a problem over a grid of two orbit elements, as a CSV (one
// row a cell), a JSON record and a heatmap (PNG and SVG) with the q_max contour.
#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstring>
#include <exception>
#include <fmt/compile.h>
#include <fmt/format.h>
#include <fmt/ranges.h>
#include <limits>
#include <map>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <thread>

#include "commands.hpp"
#include "mpi_world.hpp"
#include "typed_option.hpp"
#include "progress.hpp"
#include "csv_fields.hpp"
#include "interrupt_cleanup.hpp"
#include "output.hpp"
#include "worker_threads.hpp"
#include "qbal/cores.hpp"
#include "qbal/errors.hpp"
#include "qbal/feasible_map.hpp"
#include "qbal/optimizer.hpp"
#include "workflow_outputs.hpp"

namespace qbal::cli {

namespace {

// A guard against a mistyped size: the cells and their CSV stay in memory (about 130 bytes a cell).
constexpr std::size_t max_cells = 4'000'000;
// Gnuplot draws a picture from at most this many cells per axis (taken from the grid, not
// averaged); more would not show at the picture's size and would slow gnuplot's contouring.
constexpr std::size_t max_picture_cells_per_axis = 500;
constexpr int picture_width = 1100;
constexpr int picture_height = 850;

struct MapCommandOptions {
  std::string file;
  std::string x, y;
  int nx = 400, ny = 400;
  std::string x_range, y_range;
  std::string out;  // output_dir() says where, when empty
  int threads = 0;
  bool optimize_rest = false;
  bool no_picture = false;
  bool json = false;
};

// The pipeline --optimize-rest runs in every cell: the seeded multi-start of `qbal optimize` polished
// by NLopt's SLSQP. Not "auto": its Ipopt fallback uses the sequential MUMPS solver, which is not
// made for several threads at once.
constexpr const char* rest_pipeline = "LD_SLSQP";

// The free elements of the problem that are not axes: held at their midpoints, or optimized.
std::vector<Element> rest_elements(const Problem& problem, const MapAxis& x, const MapAxis& y) {
  std::vector<Element> rest;
  for (std::size_t k = 0; k < element_count; ++k) {
    const auto element = static_cast<Element>(k);
    if (element != x.element && element != y.element && !problem.range(element).fixed()) rest.push_back(element);
  }
  return rest;
}

std::array<double, element_count> elements_of(const Orbit& o) { return {o.a_m, o.e, o.i_rad, o.h_rad, o.g_rad}; }

// A cell's elements at its optimum (SI): the cell's own coordinates on the axes, the rest minimized
// over the problem's box (optimizer.hpp). Where no orbit of the cell clears the perigee floor there
// is nothing to optimize (and the optimizer refuses such a box): the cell's point as it is,
// infeasible at any value of the rest. Seeded, so every process that solves a cell finds the same.
std::array<double, element_count> optimal_cell(const Problem& problem, const MapAxis& x, const MapAxis& y,
                                              const std::array<double, element_count>& point) {
  Problem sub = problem;
  for (const Element axis : {x.element, y.element}) {
    const double value = point[static_cast<std::size_t>(axis)];
    sub.range(axis) = {value, value};
  }
  if (!box_reaches_perigee_limit(sub)) return point;
  OptimizeOptions options;
  options.pipeline = parse_pipeline(rest_pipeline);
  std::array<double, element_count> best = elements_of(optimize(sub, options).orbit);
  // The optimizer may nudge e or a onto the perigee limit; the cell keeps its own coordinates.
  for (const Element axis : {x.element, y.element})
    best[static_cast<std::size_t>(axis)] = point[static_cast<std::size_t>(axis)];
  return best;
}

// Per cell, the exact evaluation at the cell's optimum, recorded in `optimal`: solved here, or,
// when `solved_elsewhere` (by the other ranks of an MPI job), read from `optimal`.
MapOptions::CellEvaluator optimizing_evaluator(const Problem& problem, const MapAxis& x, const MapAxis& y,
                                               std::vector<std::array<double, element_count>>& optimal,
                                               bool solved_elsewhere) {
  return [&problem, x, y, &optimal, solved_elsewhere](std::size_t cell, const std::array<double, element_count>& point) {
    if (!solved_elsewhere) optimal[cell] = optimal_cell(problem, x, y, point);
    return point_feasibility(problem, orbit_at(optimal[cell]));
  };
}

// A cell's optimum as the bytes an MPI rank sends: the five doubles bit for bit.
std::string cell_bytes(const std::array<double, element_count>& elements) {
  return {reinterpret_cast<const char*>(elements.data()), sizeof elements};
}

std::array<double, element_count> cell_from_bytes(std::string_view bytes) {
  std::array<double, element_count> elements{};
  if (bytes.size() != sizeof elements)
    throw InternalError(fmt::format("a cell's optimum arrived as {} bytes, not {}", bytes.size(), sizeof elements));
  std::memcpy(elements.data(), bytes.data(), sizeof elements);
  return elements;
}

MapAxis make_axis(const Problem& problem, const std::string& key, int count, const std::string& range,
                  const char* key_flag, const char* range_flag) {
  const Element element = parse_element(key, key_flag);
  const MapAxis axis{element, varied_range(problem, element, key, key_flag, range, range_flag),
                     static_cast<std::size_t>(count)};
  validate(axis, range.empty() ? key_flag : range_flag);
  return axis;
}

// A computed map and what the outputs say about the elements that are not axes.
struct MapResult {
  FeasibleMap map;
  std::vector<Element> optimized;                          // minimized per cell (--optimize-rest)
  std::vector<std::array<double, element_count>> optimal;  // per cell, when `optimized` is not empty
  std::string held;                                        // for people
};

std::string describe_rest(const Problem& problem, const FeasibleMap& map, const std::vector<Element>& optimized) {
  std::vector<Element> not_held{map.x.element, map.y.element};
  not_held.insert(not_held.end(), optimized.begin(), optimized.end());
  std::string text = describe_held_elements(problem, map.reference, not_held);
  if (!optimized.empty()) {
    std::vector<std::string_view> keys;
    for (const Element el : optimized) keys.push_back(element_key(el));
    text += fmt::format("{}minimized per cell over {} ({} multi-start)", text.empty() ? "" : "; ", fmt::join(keys, ", "),
                        rest_pipeline);
  }
  return text;
}

// The CSV in pieces: its header, then blocks of rows formatted on separate threads.
std::vector<CsvBuffer> map_csv(const Problem& problem, const MapResult& result, const std::string& record_name,
                               unsigned threads) {
  const FeasibleMap& map = result.map;
  const std::string x_key(element_key(map.x.element)), y_key(element_key(map.y.element));
  std::string optimized_columns;
  for (const Element el : result.optimized) optimized_columns += fmt::format(",{}_opt", element_key(el));
  const std::string header = fmt::format(
      "# qbal {} map: exact peak charges over the sun window, one row a cell; {} records everything\n"
      "# problem: {} ({})\n"
      "# {} <= q_max = {} C/kg; {}; R_c = {} m/s^2\n"
      "# held: {}\n"
      "# feasible: true when status is ok and the objective's peak is <= q_max; empty charge: undefined (see status)\n"
      "{},{},peak_q_h_C_kg,peak_q_g_C_kg,larger_single_element_charge_C_kg,objective_peak_C_kg,feasible,status{}\n",
      QBAL_VERSION, record_name, problem.source, problem.name, describe_model(problem),
      problem.constraints.q_max_C_kg, describe_window(problem.window), problem.env.srp_accel_m_s2, result.held, x_key, y_key, optimized_columns);
  // Coordinates are formatted once each: "x," for every column, "y," for every row.
  std::vector<std::string> xs(map.x.count);
  for (std::size_t ix = 0; ix < map.x.count; ++ix)
    xs[ix] = fmt::format("{:.12g},", to_edge_units(map.x.element, map.x.value(ix)));
  // Formatting a million rows takes longer than computing them: blocks of rows on every thread.
  const std::size_t workers = thread_count(threads, map.y.count);
  std::vector<CsvBuffer> blocks(workers + 1);
  append_text(blocks[0], header);
  const auto format_block = [&](std::size_t w, const std::atomic<bool>& failed) {
    const std::size_t first_row = w * map.y.count / workers, end_row = (w + 1) * map.y.count / workers;
    // Reserved once: grown as it fills, the buffer was copied over and over into fresh pages, which
    // took more time than formatting (a cell's line is about 120 bytes; more reserve is no harm).
    constexpr std::size_t reserved_bytes_per_cell = 160;
    CsvBuffer& buffer = blocks[w + 1];
    reserve_large(buffer, (end_row - first_row) * map.x.count * (reserved_bytes_per_cell + 24 * result.optimized.size()));
    for (std::size_t iy = first_row; iy < end_row && !failed.load(std::memory_order_relaxed); ++iy) {
      const std::string y = fmt::format("{:.12g},", to_edge_units(map.y.element, map.y.value(iy)));
      for (std::size_t ix = 0; ix < map.x.count; ++ix) {
        const PointFeasibility& c = map.at(ix, iy);
        append_text(buffer, xs[ix]);
        append_text(buffer, y);
        append_fields(buffer, c.peak_q_h_C_kg, c.peak_q_g_C_kg, c.peak_q_C_kg, c.objective_peak_C_kg,
                      c.feasible ? "true" : "false");
        append_text(buffer, to_string(c.status));
        for (const Element el : result.optimized)
          fmt::format_to(fmt::appender(buffer), FMT_COMPILE(",{:.12g}"),
                         to_edge_units(el, result.optimal[iy * map.x.count + ix][static_cast<std::size_t>(el)]));
        buffer.push_back('\n');
      }
    }
  };
  on_worker_threads(workers, format_block);
  return blocks;
}

struct CellCounts {
  std::size_t feasible = 0;
  std::map<std::string, std::size_t> by_status;
  std::optional<std::size_t> least;  // index of the cell with the least defined objective peak
};

CellCounts count_cells(const FeasibleMap& map) {
  CellCounts counts;
  std::optional<double> least;
  for (std::size_t k = 0; k < map.cells.size(); ++k) {
    const PointFeasibility& c = map.cells[k];
    counts.feasible += c.feasible;
    ++counts.by_status[std::string(to_string(c.status))];
    const auto peak = c.objective_peak_C_kg;
    if (peak && c.status == PointStatus::ok && (!least || *peak < *least)) {
      least = *peak;
      counts.least = k;
    }
  }
  return counts;
}

nlohmann::json axis_json(const MapAxis& axis) {
  return {{"element", element_key(axis.element)},
          {"lo", to_edge_units(axis.element, axis.range.lo)},
          {"hi", to_edge_units(axis.element, axis.range.hi)},
          {"count", axis.count}};
}

// What the picture shows for one cell besides its colour.
enum class CellMark { none, charge_undefined, below_surface, below_altitude_limit };

// The five elements of a cell (SI): the reference with the axes set, or the optimized ones.
std::array<double, element_count> cell_elements(const MapResult& result, std::size_t ix, std::size_t iy) {
  if (!result.optimal.empty()) return result.optimal[iy * result.map.x.count + ix];
  return map_cell_point(result.map.reference, result.map.x, ix, result.map.y, iy);
}

CellMark mark_of(const PointFeasibility& c, const Problem& problem, const std::array<double, element_count>& x) {
  const Orbit orbit = orbit_at(x);
  if (orbit.a_m * (1.0 - orbit.e) < problem.env.earth_radius_m) return CellMark::below_surface;
  if (!c.objective_peak_C_kg) return CellMark::charge_undefined;
  return c.status == PointStatus::perigee_too_low ? CellMark::below_altitude_limit : CellMark::none;
}

// "peak |q_h|", "peak |q (switched h,g)|", ...: what the picture shows.
std::string objective_symbol(const Objective& objective) { return fmt::format("peak |{}|", objective_charge_symbol(objective)); }

struct MarkStyle {
  CellMark mark;
  std::array<unsigned char, 4> rgba;
  const char* legend;
};
constexpr std::array<MarkStyle, 3> mark_styles{{
    {CellMark::charge_undefined, {205, 205, 205, 255}, "charge undefined (e = 0, i = 0 or 180 deg, or no authority)"},
    {CellMark::below_surface, {90, 90, 90, 255}, "perigee below the Earth's surface"},
    // Opaque like the others: drawn translucent over the heatmap it looked unlike its key swatch,
    // which gnuplot draws over the key's white. These cells are infeasible; the CSV has their charge.
    {CellMark::below_altitude_limit, {145, 145, 145, 255}, "perigee below the problem's minimum altitude"},
}};

// The q_max contour's key entry. "Feasible on the low side" read as the low end of an axis; the
// side meant is that of the lower charges, the darker colours (feasible there unless an overlay
// says the perigee is too low).
std::string contour_legend(const Problem& problem) {
  return fmt::format("{} = q_max = {} C/kg; the peak is below q_max on its darker side",
                     objective_symbol(problem.objective), problem.constraints.q_max_C_kg);
}

// Grid indices the picture uses along one axis: all of them, or evenly spread ones, ends included.
std::vector<std::size_t> picture_indices(std::size_t count) {
  const std::size_t n = std::min(count, max_picture_cells_per_axis);
  std::vector<std::size_t> out(n);
  for (std::size_t k = 0; k < n; ++k)
    out[k] = static_cast<std::size_t>(std::llround(static_cast<double>(k) * static_cast<double>(count - 1) /
                                                   static_cast<double>(n - 1)));
  return out;
}

template <class T>
std::string_view bytes_of(const std::vector<T>& v) {
  return {reinterpret_cast<const char*>(v.data()), v.size() * sizeof(T)};
}

// Log colour range: the 0.5% and 99.5% quantiles of the positive peaks, so that a few cells next to
// a singular place (where the charge grows without bound) do not wash out the rest of the map.
std::pair<double, double> colour_range(std::vector<double> peaks, double q_max) {
  std::erase_if(peaks, [](double v) { return !(v > 0.0) || !std::isfinite(v); });
  if (peaks.empty()) return {q_max / 10.0, q_max * 10.0};
  const auto quantile = [&](double p) {
    auto it = peaks.begin() + static_cast<std::ptrdiff_t>(p * static_cast<double>(peaks.size() - 1));
    std::nth_element(peaks.begin(), it, peaks.end());
    return *it;
  };
  const double lo = quantile(0.005), hi = quantile(0.995);
  return hi > lo * 1.0001 ? std::pair{lo, hi} : std::pair{lo / 3.0, lo * 3.0};
}

// Where the colour bar is labelled. gnuplot labels a log axis at powers of ten only, so a map whose
// charges span less than a decade had a bare colour bar. The ticks are chosen here: at powers of
// ten (every second or third one when there are many), else at 1, 2 and 5 times them, else at
// every digit, the first of these that gives three ticks; failing all, at both ends and between.
std::vector<double> colour_ticks(double lo, double hi) {
  constexpr std::size_t most_ticks = 10;
  const auto ticks_at = [&](std::initializer_list<double> mantissas) {
    std::vector<double> ticks;
    for (int k = static_cast<int>(std::floor(std::log10(lo))); k <= static_cast<int>(std::ceil(std::log10(hi))); ++k)
      for (const double m : mantissas)
        if (const double v = m * std::pow(10.0, k); v >= lo * (1 - 1e-12) && v <= hi * (1 + 1e-12)) ticks.push_back(v);
    return ticks;
  };
  if (const auto decades = ticks_at({1}); decades.size() >= 3) {
    const std::size_t stride = (decades.size() + most_ticks - 1) / most_ticks;
    std::vector<double> ticks;
    for (std::size_t k = 0; k < decades.size(); k += stride) ticks.push_back(decades[k]);
    return ticks;
  }
  if (auto ticks = ticks_at({1, 2, 5}); ticks.size() >= 3) return ticks;
  if (auto ticks = ticks_at({1, 2, 3, 4, 5, 6, 7, 8, 9}); ticks.size() >= 3) return ticks;
  return {lo, std::sqrt(lo * hi), hi};
}

// The tick list for `set cbtics`, each labelled with three significant digits, or as many more as it
// takes for neighbours to read differently (a range narrower than a part in a thousand).
std::string gnuplot_tics(const std::vector<double>& ticks) {
  int digits = 3;
  const auto label = [&](double v) { return fmt::format("{:.{}g}", v, digits); };
  for (std::size_t k = 1; k < ticks.size() && digits < 17; ++k)
    if (label(ticks[k]) == label(ticks[k - 1])) {
      ++digits;
      k = 0;
    }
  std::string list;
  for (const double v : ticks) list += fmt::format("{}\"{}\" {:.17g}", list.empty() ? "" : ", ", label(v), v);
  return "(" + list + ")";
}

nlohmann::json render_map_picture(StagedOutputs& outputs, const std::string& stem, const Problem& problem,
                                  const MapResult& result) {
  const FeasibleMap& map = result.map;
  const std::vector<std::size_t> px = picture_indices(map.x.count), py = picture_indices(map.y.count);
  std::vector<double> peaks;
  std::vector<float> values(px.size() * py.size()), levels(values.size());
  std::vector<unsigned char> masks(values.size() * 4, 0);
  std::array<bool, mark_styles.size()> present{};
  for (std::size_t j = 0; j < py.size(); ++j)
    for (std::size_t i = 0; i < px.size(); ++i) {
      const PointFeasibility& c = map.at(px[i], py[j]);
      if (const auto peak = c.objective_peak_C_kg) peaks.push_back(*peak);
    }
  const auto [lo, hi] = colour_range(peaks, problem.constraints.q_max_C_kg);
  const std::vector<double> ticks = colour_ticks(lo, hi);
  // Contour levels are log charges; gnuplot stops a contour at undefined (NaN) cells.
  const double log_of_zero = std::log10(std::numeric_limits<double>::min());
  const float undefined = std::numeric_limits<float>::quiet_NaN();
  for (std::size_t j = 0; j < py.size(); ++j)
    for (std::size_t i = 0; i < px.size(); ++i) {
      const std::size_t k = j * px.size() + i;
      const PointFeasibility& c = map.at(px[i], py[j]);
      const auto peak = c.objective_peak_C_kg;
      values[k] = peak ? static_cast<float>(std::clamp(*peak, lo, hi)) : undefined;
      levels[k] = !peak ? undefined : static_cast<float>(*peak > 0.0 ? std::log10(*peak) : log_of_zero);
      const CellMark mark = mark_of(c, problem, cell_elements(result, px[i], py[j]));
      for (std::size_t s = 0; s < mark_styles.size(); ++s)
        if (mark_styles[s].mark == mark) {
          std::memcpy(&masks[4 * k], mark_styles[s].rgba.data(), 4);
          present[s] = true;
        }
    }

  const Element xe = map.x.element, ye = map.y.element;
  const double x0 = to_edge_units(xe, map.x.range.lo), x1 = to_edge_units(xe, map.x.range.hi);
  const double y0 = to_edge_units(ye, map.y.range.lo), y1 = to_edge_units(ye, map.y.range.hi);
  const double dx = (x1 - x0) / static_cast<double>(px.size() - 1), dy = (y1 - y0) / static_cast<double>(py.size() - 1);
  const std::string array = fmt::format("binary array=({},{}) dx={:.17g} dy={:.17g}", px.size(), py.size(), dx, dy);
  const std::string values_file = gnuplot_quote(outputs.scratch_file("values.f32", bytes_of(values)).string());
  const std::string levels_file = gnuplot_quote(outputs.scratch_file("levels.f32", bytes_of(levels)).string());
  const std::string masks_file = gnuplot_quote(outputs.scratch_file("masks.rgba", bytes_of(masks)).string());
  const double q_max = problem.constraints.q_max_C_kg;
  const bool contour = !peaks.empty() && *std::min_element(peaks.begin(), peaks.end()) < q_max &&
                       *std::max_element(peaks.begin(), peaks.end()) > q_max;

  std::string plot = fmt::format("plot {} {} origin=({:.17g},{:.17g}) format='%float' with image notitle, \\\n"
                                 "     {} {} origin=({:.17g},{:.17g}) format='%uchar' with rgbalpha notitle",
                                 values_file, array, x0, y0, masks_file, array, x0, y0);
  if (contour)
    plot += fmt::format(", \\\n     $contour with lines lw 2.5 lc rgb '#e41a1c' title {}",
                        gnuplot_quote(contour_legend(problem)));
  else
    plot += fmt::format(", \\\n     keyentry with lines lw 0 lc rgb 'white' title {}",
                        gnuplot_quote(fmt::format("{} is nowhere equal to q_max = {} C/kg",
                                                  objective_symbol(problem.objective), q_max)));
  for (std::size_t s = 0; s < mark_styles.size(); ++s)
    if (present[s])
      plot += fmt::format(", \\\n     keyentry with boxes fs transparent solid {:.3f} border lc rgb 'black' "
                          "fc rgb '#{:02x}{:02x}{:02x}' title {}",
                          mark_styles[s].rgba[3] / 255.0, mark_styles[s].rgba[0], mark_styles[s].rgba[1],
                          mark_styles[s].rgba[2], gnuplot_quote(mark_styles[s].legend));

  const std::string objective_name = problem.objective.larger_single_element_charge
                                         ? "max(peak |q_h|, peak |q_g|), the larger single-element charge"
                                         : objective_symbol(problem.objective);
  const std::string title = fmt::format(
      "{} over the {}\n{}\n{}\nheld: {}", objective_name, describe_window(problem.window), describe_model(problem),
      problem.name, result.held);
  const std::string footnote =
      fmt::format("qbal {} · R_c = {} m/s^2 · {} x {} cells{} · constants in {}.json", QBAL_VERSION,
                  problem.env.srp_accel_m_s2, map.x.count, map.y.count,
                  px.size() < map.x.count || py.size() < map.y.count
                      ? fmt::format(" (picture drawn from {} x {} of them)", px.size(), py.size())
                      : std::string(),
                  stem);
  const PictureFiles files{outputs.picture(stem + ".png"), outputs.picture(stem + ".svg"), picture_width,
                           picture_height};
  // Traced once, before both passes: a datablock outlives png_and_svg's `reset`, and tracing took
  // 0.4 s of each pass on a 500 x 500 picture grid. After a reset of its own, like each pass, so
  // that no setting of the user's ~/.gnuplot shapes it.
  const std::string contour_table = fmt::format(
      R"(reset
set contour base
set cntrparam levels discrete {:.17g}
unset surface
set table $contour
splot {} {} origin=({:.17g},{:.17g},0) format='%float' using 1 with lines
unset table
)",
      std::log10(q_max), levels_file, array, x0, y0);
  const std::string script = fmt::format(
      R"(set encoding utf8
set title {title}
set xlabel {xlabel}
set ylabel {ylabel}
set xrange [{x0:.17g} - {dx:.17g} / 2:{x1:.17g} + {dx:.17g} / 2]
set yrange [{y0:.17g} - {dy:.17g} / 2:{y1:.17g} + {dy:.17g} / 2]
set logscale cb
set cbrange [{lo:.17g}:{hi:.17g}]
set cbtics {cbtics}
set cblabel {cblabel}
set palette defined (0 '#440154', 1 '#3b528b', 2 '#21918c', 3 '#5ec962', 4 '#fde725')
set lmargin at screen 0.09
set rmargin at screen 0.82
set tmargin at screen 0.88
set bmargin at screen 0.22
set key at screen 0.09, screen 0.125 left top vertical Left reverse nobox samplen 3 maxrows 4
set tics out
set label 1 {footnote} at screen 0.01, screen 0.02 font ',9'
)",
      fmt::arg("x0", x0), fmt::arg("y0", y0), fmt::arg("x1", x1), fmt::arg("y1", y1), fmt::arg("dx", dx),
      fmt::arg("dy", dy),
      fmt::arg("title", gnuplot_quote(title)), fmt::arg("xlabel", gnuplot_quote(element_label(xe))),
      fmt::arg("ylabel", gnuplot_quote(element_label(ye))), fmt::arg("lo", lo), fmt::arg("hi", hi),
      fmt::arg("cblabel", gnuplot_quote(fmt::format("{} (C/kg), log scale, clipped to the 0.5%..99.5% quantiles",
                                                    objective_symbol(problem.objective)))),
      fmt::arg("footnote", gnuplot_quote(footnote)), fmt::arg("cbtics", gnuplot_tics(ticks)));
  outputs.render(contour_table + png_and_svg(files, script, plot + "\n"));
  nlohmann::json overlays = nlohmann::json::array();
  for (std::size_t s = 0; s < mark_styles.size(); ++s)
    if (present[s]) overlays.push_back({{"legend", mark_styles[s].legend}, {"rgba", mark_styles[s].rgba}});
  return {{"width_px", picture_width},
          {"height_px", picture_height},
          {"cells_drawn", {px.size(), py.size()}},
          {"colour_range_C_kg", {lo, hi}},
          {"colour_ticks_C_kg", ticks},
          {"q_max_contour", contour},
          {"q_max_contour_legend", contour ? nlohmann::json(contour_legend(problem)) : nlohmann::json()},
          {"overlays", overlays}};
}

void run_map(const MapCommandOptions& opt) {
  const Problem problem = load_problem(opt.file);
  const MapAxis x = make_axis(problem, opt.x, opt.nx, opt.x_range, "--x", "--x-range");
  const MapAxis y = make_axis(problem, opt.y, opt.ny, opt.y_range, "--y", "--y-range");
  if (x.element == y.element) throw InputError("--y", opt.y, "an element other than --x");
  if (x.count * y.count > max_cells)
    throw InputError("--nx, --ny", fmt::format("{} x {}", x.count, y.count),
                     fmt::format("at most {} cells in all", max_cells));
  MapResult result;
  if (opt.optimize_rest) {
    result.optimized = rest_elements(problem, x, y);
    if (result.optimized.empty())
      throw InputError("--optimize-rest", "given", "a problem with a free element besides the two axes");
  }
  // Under mpirun rank 0 alone writes and prints; with --optimize-rest the other ranks solve its
  // cells (docs/scale.md). Only once the input is checked: every rank refuses a bad one alike.
  MpiWorld world;
  const std::array<double, element_count> reference = reference_point(problem);
  const SolveRow solve_cell = [&](std::size_t cell) {
    return cell_bytes(optimal_cell(problem, x, y, map_cell_point(reference, x, cell % x.count, y, cell / x.count)));
  };
  if (world.serves(solve_cell)) return;
  StagedOutputs outputs(output_dir(opt.out, opt.file, "map"), "--out");
  const auto threads = static_cast<unsigned>(opt.threads);  // 0: one per usable core (thread_count)

  {
    Progress progress("map cells", x.count * y.count);  // its last line, if any, times the cells alone
    MapOptions options;
    options.threads = threads;
    options.on_cells_done = [&progress](std::size_t n) { progress.advance(n); };
    if (opt.optimize_rest) {
      result.optimal.resize(x.count * y.count);
      const bool on_ranks = world.active();
      if (on_ranks) {
        world.run(
            0, result.optimal.size(),
            [&](std::size_t cell, std::string bytes) {
              result.optimal[cell] = cell_from_bytes(bytes);
              progress.advance(1);
            },
            [&](std::size_t cell) {
              const auto point = map_cell_point(reference, x, cell % x.count, y, cell / x.count);
              return fmt::format("the map cell {} = {}, {} = {}", element_key(x.element),
                                 format_number(to_edge_units(x.element, point[static_cast<std::size_t>(x.element)])),
                                 element_key(y.element),
                                 format_number(to_edge_units(y.element, point[static_cast<std::size_t>(y.element)])));
            },
            RowCost::milliseconds);
        options.on_cells_done = {};  // counted as the ranks delivered them
      }
      options.evaluate_cell = optimizing_evaluator(problem, x, y, result.optimal, on_ranks);
    }
    result.map = feasible_map(problem, x, y, options);
  }
  const FeasibleMap& map = result.map;
  result.held = describe_rest(problem, map, result.optimized);

  const std::string stem = fmt::format("map_{}_{}", element_key(x.element), element_key(y.element));
  const CellCounts counts = count_cells(map);
  nlohmann::json record = problem_record(problem);
  record["command"] = "map";
  record["x"] = axis_json(x);
  record["y"] = axis_json(y);
  std::vector<Element> not_held{x.element, y.element};
  not_held.insert(not_held.end(), result.optimized.begin(), result.optimized.end());
  record["held"] = held_elements_json(problem, map.reference, not_held);
  nlohmann::json optimized = nlohmann::json::array();
  for (const Element el : result.optimized) optimized.push_back(element_key(el));
  record["optimized_per_cell"] = optimized;
  record["free_elements_not_on_an_axis"] =
      result.optimized.empty() ? "held at the midpoint of their range"
                               : fmt::format("minimized per cell: {} multi-start of qbal optimize, seed {}", rest_pipeline,
                                             problem.solver.seed);
  record["cells"] = {{"total", map.cells.size()}, {"feasible", counts.feasible}, {"by_status", counts.by_status}};
  record["columns"] = {
      {element_key(x.element), element_label(x.element)},
      {element_key(y.element), element_label(y.element)},
      {"peak_q_h_C_kg", "max over the sun window of the constant |q_h| (C/kg), always lit (the balance laws); empty "
                        "where undefined"},
      {"peak_q_g_C_kg", "max over the sun window of the constant |q_g| (C/kg), always lit (the balance laws); empty "
                        "where undefined"},
      {"larger_single_element_charge_C_kg",
       "the larger of the two (C/kg), for comparison: no constant charge holds both; empty where either is undefined"},
      {"objective_peak_C_kg", "the objective's peak over the sun window (C/kg); empty where undefined"},
      {"feasible", "true when status is ok and the objective's peak is <= q_max, else false"},
      {"status", "ok | circular_orbit | equatorial_orbit | no_authority | dependent_rates | uncertified | perigee_too_low (of the objective's "
                 "charge)"},
      {"<element>_opt", "with --optimize-rest: the cell's minimizing value of that element (km, deg)"}};
  {
    // The CSV is formatted while gnuplot draws: each took about half of a 1000 x 1000 run.
    std::vector<CsvBuffer> csv;
    std::exception_ptr csv_failure;
    {
      std::optional<std::jthread> formatter;
      {
        // Started with the interrupts blocked, which its helpers inherit: while this thread blocks
        // them to spawn gnuplot, an interrupt must wait for it, not run its handler on a thread
        // that does not block them (interrupt_cleanup.hpp, InterruptsBlocked).
        const InterruptsBlocked on_this_thread_only;
        formatter.emplace([&] {
          try {
            csv = map_csv(problem, result, stem + ".json", threads);
          } catch (...) {
            csv_failure = std::current_exception();
          }
        });
      }
      if (!opt.no_picture) record["picture"] = render_map_picture(outputs, stem, problem, result);
    }  // joins the formatter
    if (csv_failure) std::rethrow_exception(csv_failure);
    // Streamed to its temporary now: handed to commit() as strings, the buffers were first copied
    // whole, which cost about as much as formatting them.
    outputs.stream(stem + ".csv", [&csv](std::ostream& out) {
      for (const CsvBuffer& part : csv) out.write(part.data(), static_cast<std::streamsize>(part.size()));
    });
  }
  const std::string record_text = json_text(record, 2) + "\n";
  outputs.add(stem + ".json", record_text);
  const auto written = outputs.commit();
  if (opt.json) {
    // The record for a script, as optimize --json gives its own: the map_X_Y.json just written.
    fmt::print("{}", record_text);
    return;
  }

  fmt::print("qbal map: {} x {} cells of {} x {}; {}; {}; held: {}\n", x.count, y.count, element_key(x.element),
             element_key(y.element), describe_model(problem), describe_window(problem.window), result.held);
  // A free element held at its midpoint can hide the least charge: leo_paper.toml's e x g map gave
  // 3.78e-6 C/kg at h = 180 deg where optimize finds 1e-12 at h = 270.
  if (!opt.optimize_rest)
    if (const std::vector<Element> rest = rest_elements(problem, x, y); !rest.empty()) {
      std::vector<std::string_view> keys;
      for (const Element el : rest) keys.push_back(element_key(el));
      fmt::print("the free {} {} held at the midpoint of {} range; --optimize-rest minimizes over {} in every cell\n",
                 fmt::join(keys, ", "), rest.size() == 1 ? "is" : "are", rest.size() == 1 ? "its" : "their",
                 rest.size() == 1 ? "it" : "them");
    }
  fmt::print("feasible cells ({} <= q_max = {} C/kg): {} of {} ({:.1f}%)\n", objective_key(problem.objective),
             problem.constraints.q_max_C_kg, counts.feasible, map.cells.size(),
             100.0 * static_cast<double>(counts.feasible) / static_cast<double>(map.cells.size()));
  if (counts.least) {
    const std::size_t ix = *counts.least % x.count, iy = *counts.least / x.count;
    fmt::print("least {}: {:.6e} C/kg at {} = {:.6g}, {} = {:.6g}\n", objective_key(problem.objective),
               *map.cells[*counts.least].objective_peak_C_kg, element_key(x.element),
               to_edge_units(x.element, x.value(ix)), element_key(y.element), to_edge_units(y.element, y.value(iy)));
  }
  for (const auto& path : written) fmt::print("wrote {}\n", path.string());
}

}  // namespace

void register_map_command(CLI::App& app) {
  auto opt = std::make_shared<MapCommandOptions>();
  CLI::App* cmd = app.add_subcommand(
      "map",
      "Map the peak charge over two orbit elements. The map is a grid of exact peaks. Example:\n"
      "  qbal map problems/leo_paper.toml --x e --y g_deg --nx 400 --ny 400 --out maps/\n"
      "Each cell evaluates the problem's objective at its orbit, with the problem's law set, dipole, shadow,\n"
      "environment and sun window. How depends on the objective: larger_single_element_charge, and\n"
      "constant:h or constant:g without a shadow, come from the closed-form balancing laws (the peak over\n"
      "the window is exact; microseconds a cell); with a shadow, constant:h or constant:g come from the\n"
      "shadow's own peak search over the window (docs/shadow.md; about 0.1 to 0.2 ms of CPU a cell).\n"
      "Every other objective (the default switched:h+g, any switched:SET, constant holding a, e or i)\n"
      "solves a charge profile in every cell: the least-peak history holding the set, at sun longitudes\n"
      "searched on a grid and refined by Brent's method over the window, from the secular SRP rates\n"
      "whatever the law set (docs/charge_profiles.md; about a millisecond of CPU a cell: use a coarser\n"
      "grid). The other three elements are held: fixed ones at their value,\n"
      "free ones at the midpoint of their range, unless --optimize-rest: then the objective is minimized\n"
      "over the free ones in every cell. Writes map_X_Y.csv (one row a cell), map_X_Y.json (law set,\n"
      "polarity, constants, qbal version) and a heatmap of the objective's peak charge on a log scale\n"
      "with its q_max contour, map_X_Y.png and .svg. Uses every core; the result is the same whatever\n"
      "the thread count.");
  add_problem_file(*cmd, opt->file);
  cmd->add_option("--x", opt->x, "element on the horizontal axis: a_km | e | i_deg | h_deg | g_deg")->required();
  cmd->add_option("--y", opt->y, "element on the vertical axis (another one)")->required();
  // Each axis alone up to the whole grid's cap, the other at its least (2).
  add_integer_option(*cmd, "--nx", opt->nx, "grid points along x, ends included (default 400, at least 2)", 2, max_cells / 2);
  add_integer_option(*cmd, "--ny", opt->ny, "grid points along y (default 400)", 2, max_cells / 2);
  cmd->add_option("--x-range", opt->x_range,
                  "LO:HI in the element's units (km, deg): overrides the problem's range; needed when the\n"
                  "element is fixed in the problem (write --x-range=-10:10 for a negative LO)");
  cmd->add_option("--y-range", opt->y_range, "LO:HI for the y element");
  add_out_option(*cmd, opt->out, "FILE");
  add_integer_option(*cmd, "--threads", opt->threads, "worker threads (default 0: one per core)", 0, max_threads,
                     " (0: one per core)");
  cmd->add_flag("--optimize-rest", opt->optimize_rest,
               "minimize the objective over the free elements that are not axes, in every cell (the seeded\n"
               "LD_SLSQP multi-start of qbal optimize, about a millisecond a cell: use a coarser grid); their\n"
               "optimal values become extra CSV columns <element>_opt; under mpirun the other ranks solve the\n"
               "cells (docs/scale.md)");
  cmd->add_flag("--no-picture", opt->no_picture, "write the CSV and JSON only (no gnuplot)");
  cmd->add_flag("--json", opt->json, "print the record (map_X_Y.json, also written) instead of the summary");
  cmd->callback([opt] { run_map(*opt); });
}

}  // namespace qbal::cli
