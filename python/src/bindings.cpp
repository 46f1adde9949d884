// qbal._core: the C++ library seen from Python. NumPy arrays in and out, km/deg/C/kg at this
// edge as everywhere else, every qbal::InputError turned into qbal.InputError (a ValueError) with
// the field, value and allowed values as attributes. The pure-Python layer (python/qbal) adds
// broadcasting, the Problem fields and the Summary class; docs/python.md is the user's guide.
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstring>
#include <exception>
#include <fmt/format.h>
#include <fmt/ranges.h>
#include <limits>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <thread>
#include <vector>

#include "qbal/batch_peak.hpp"
#include "qbal/cores.hpp"
#include "qbal/errors.hpp"
#include "qbal/evaluation.hpp"
#include "qbal/feasible_map.hpp"
#include "qbal/feasible_region.hpp"
#include "qbal/limits_study.hpp"
#include "qbal/number_text.hpp"
#include "qbal/optimizer.hpp"
#include "qbal/peak.hpp"
#include "qbal/problem.hpp"
#include "qbal/shadow_evaluation.hpp"

namespace py = pybind11;

namespace qbal {
namespace {

// ---- Errors ----

PyObject* input_error_type = nullptr;
PyObject* solver_error_type = nullptr;

void raise_input_error(const InputError& error) {
  py::object exception = py::reinterpret_borrow<py::object>(input_error_type)(error.what());
  exception.attr("field") = error.field();
  exception.attr("value") = error.value();
  exception.attr("allowed") = error.allowed();
  if (const auto* file_error = dynamic_cast<const ProblemFileError*>(&error)) {
    exception.attr("file") = file_error->file();
    exception.attr("line") = file_error->line();
  }
  PyErr_SetObject(input_error_type, exception.ptr());
}

// Every exception of the library reaches Python as one: InputError as qbal.InputError, a broken
// invariant or a solver that threw (InternalError, nlopt's exceptions) as qbal.SolverError. Memory
// and Python's own errors keep pybind11's translation.
void translate(std::exception_ptr thrown) {
  try {
    if (thrown) std::rethrow_exception(thrown);
  } catch (const InputError& error) {
    raise_input_error(error);
  } catch (const py::error_already_set&) {
    throw;
  } catch (const py::builtin_exception&) {
    throw;
  } catch (const std::bad_alloc&) {
    throw;
  } catch (const std::exception& error) {
    PyErr_SetString(solver_error_type, error.what());
  }
}

// ---- Small conversions ----

double as_number(py::handle value, std::string_view field) {
  try {
    return value.cast<double>();
  } catch (const py::cast_error&) {
    throw InputError(std::string(field), py::repr(value).cast<std::string>(), "a number");
  }
}

std::string as_text(py::handle value, std::string_view field, std::string_view allowed) {
  if (!py::isinstance<py::str>(value))
    throw InputError(std::string(field), py::repr(value).cast<std::string>(), std::string(allowed));
  return value.cast<std::string>();
}

// A sun longitude (deg): a number is one date, a pair (lo, hi) a window.
SunWindow as_window(py::handle value) {
  constexpr std::string_view field = "sun_longitude_deg";
  if (py::isinstance<py::str>(value) || !py::isinstance<py::sequence>(value))
    return SunWindow::at(units::deg_to_rad(as_number(value, field)));
  const auto pair = value.cast<py::sequence>();
  if (pair.size() != 2)
    throw InputError(std::string(field), py::repr(value).cast<std::string>(), "a number or a pair (lo, hi) in deg");
  const double lo_deg = as_number(pair[0], field), hi_deg = as_number(pair[1], field);
  // Judged in degrees as passed, not after the round trip through radians.
  if (const auto why = sun_window_refusal_deg(lo_deg, hi_deg))
    throw InputError(std::string(field), fmt::format("{}:{}", lo_deg, hi_deg), *why);  // as ranges are shown
  return {units::deg_to_rad(lo_deg), units::deg_to_rad(hi_deg)};
}

py::object optional_value(const std::optional<double>& value) {
  return value ? py::object(py::float_(*value)) : py::object(py::none());
}

double value_or_nan(const std::optional<double>& value) {
  return value.value_or(std::numeric_limits<double>::quiet_NaN());
}

py::dict edge_unit_elements(const std::array<double, element_count>& si) {
  py::dict out;
  for (const Element el : all_elements) out[py::str(std::string(element_key(el)))] = edge_units_shown(el, si[index(el)]);
  return out;
}

std::uint64_t as_seed(py::handle value) {
  if (!py::isinstance<py::int_>(value) || value.cast<py::int_>() < py::int_(0))
    throw InputError("seed", py::repr(value).cast<std::string>(), "an integer >= 0");
  return value.cast<std::uint64_t>();
}

// ---- Settings: one table for qbal.Problem(**fields) and qbal.evaluate(..., **settings) ----

// An element: a number fixes it, a pair (lo, hi) is a free range (in its edge unit).
ElementRange as_range(py::handle value, Element el) {
  const std::string field(element_key(el));
  if (!py::isinstance<py::str>(value) && py::isinstance<py::sequence>(value)) {
    const auto pair = value.cast<py::sequence>();
    if (pair.size() != 2)
      throw InputError(field, py::repr(value).cast<std::string>(), "a number or a pair (lo, hi)");
    const double lo = as_number(pair[0], field), hi = as_number(pair[1], field);
    // Judged as given, before the conversion: 1e308 km would overflow to inf and be shown so.
    validate_element_edge(el, lo, hi);
    return {from_edge_units(el, lo), from_edge_units(el, hi)};
  }
  const double v = as_number(value, field);
  validate_element_edge(el, v, v);
  return {from_edge_units(el, v), from_edge_units(el, v)};
}

// One row per keyword: its name, its documentation (units included), whether qbal.evaluate takes
// it too (otherwise only qbal.Problem does), and how it sets a Problem. A new setting of the
// library is one more row here: qbal.Problem, qbal.evaluate and their docstrings read this table.
struct Field {
  const char* name;
  const char* doc;
  bool evaluate;
  void (*apply)(Problem& problem, py::handle value);
};

template <Element el>
void set_element(Problem& p, py::handle v) {
  p.range(el) = as_range(v, el);
}

const std::array<Field, 21> fields{{
    {"name", "a name for reports (text)", false,
     [](Problem& p, py::handle v) { p.name = as_text(v, "name", "a text"); }},
    {"model",
     "law set: 'secular' (time averages, the default; qbal.evaluate runs it on the vectorized batch path), "
     "'paper' (the paper's printed laws) or 'quadrature' (numerical averages of the actual forces)",
     true,
     [](Problem& p, py::handle v) {
       p.law_set = parse_law_set(as_text(v, "model", "'secular', 'paper' or 'quadrature'"), "model");
     }},
    {"dipole", "dipole polarity: 'earth' (m = -z, the real Earth, default) or 'paper' (m = +z, the paper's signs)",
     true,
     [](Problem& p, py::handle v) {
       p.env.dipole = parse_dipole_polarity(as_text(v, "dipole", "'earth' or 'paper'"), "dipole");
     }},
    {"srp_accel_m_s2", "SRP acceleration R_c (m/s^2); default 9.2e-5, the paper's LEO case (4.2e-5 at GSO)", true,
     [](Problem& p, py::handle v) { set_environment_constant(p.env, "srp_accel_m_s2", as_number(v, "srp_accel_m_s2")); }},
    {"sun_longitude_deg",
     "sun true longitude (deg): a number is one date, a pair (lo, hi) a window over which the peaks are "
     "taken exactly; default 0 in qbal.evaluate, (0, 360) (a whole year) in qbal.Problem",
     true, [](Problem& p, py::handle v) { p.window = as_window(v); }},
    {"mu_km3_s2", "Earth's GM (km^3/s^2); default 398600", true,
     [](Problem& p, py::handle v) { set_environment_constant(p.env, "mu_km3_s2", as_number(v, "mu_km3_s2")); }},
    {"dipole_T_km3", "dipole strength B0 (T km^3); default 8e6", true,
     [](Problem& p, py::handle v) { set_environment_constant(p.env, "dipole_T_km3", as_number(v, "dipole_T_km3")); }},
    {"earth_rotation_rad_s", "Earth's rotation rate omega_E (rad/s); default pi/43200", true,
     [](Problem& p, py::handle v) {
       set_environment_constant(p.env, "earth_rotation_rad_s", as_number(v, "earth_rotation_rad_s"));
     }},
    {"obliquity_deg", "obliquity of the ecliptic (deg); default 23.439", true,
     [](Problem& p, py::handle v) { set_environment_constant(p.env, "obliquity_deg", as_number(v, "obliquity_deg")); }},
    {"earth_radius_km", "Earth's radius (km), for the perigee altitude; default 6378.137", true,
     [](Problem& p, py::handle v) { set_environment_constant(p.env, "earth_radius_km", as_number(v, "earth_radius_km")); }},
    {"shadow",
     "the Earth's shadow: 'none' (always lit, the paper's model; default), 'cylindrical' (SRP off in the umbra) or "
     "'conical' (umbra and penumbra, SRP scaled by the visible part of the sun's disk); in qbal.evaluate the "
     "peaks are then the secular laws' over the lit arcs",
     true,
     [](Problem& p, py::handle v) {
       p.shadow = parse_shadow_model(as_text(v, "shadow", "'none', 'cylindrical' or 'conical'"), "shadow");
     }},
    {"q_max_C_kg", "technology limit on the peak charge (C/kg); default 0.03", true,
     [](Problem& p, py::handle v) { p.constraints.q_max_C_kg = as_number(v, "q_max_C_kg"); }},
    {"a_km", "semi-major axis (km): a number fixes it, a pair (lo, hi) is a free range; required", false,
     set_element<Element::a>},
    {"e", "eccentricity, in [0, 1): a number or a pair (lo, hi); required", false, set_element<Element::e>},
    {"i_deg", "inclination (deg, 0..180): a number or a pair (lo, hi); required", false, set_element<Element::i>},
    {"h_deg", "longitude of the ascending node (deg): a number or a pair (lo, hi); required", false,
     set_element<Element::h>},
    {"g_deg", "argument of perigee (deg): a number or a pair (lo, hi); required", false, set_element<Element::g>},
    {"objective",
     "what is minimized, the key every output and the batch CSV's objective column use: 'switched:h+g' "
     "(default; the least-peak switched history holding h and g), 'switched:SET' (SET: elements joined by '+'), "
     "'constant:X' (one constant charge holding X) or 'larger_single_element_charge' (the larger of the constant "
     "q_h and q_g, for comparison)",
     false,
     [](Problem& p, py::handle v) {
       p.objective = parse_objective(as_text(v, "objective", objective_keys_allowed()), "objective");
     }},
    {"perigee_altitude_min_km", "least perigee altitude a (1 - e) - R_E (km); default 0", false,
     [](Problem& p, py::handle v) {
       p.constraints.perigee_altitude_min_m = units::km_to_m(as_number(v, "perigee_altitude_min_km"));
     }},
    {"pipeline", "solver pipeline: 'auto' (default), 'ipopt', an NLopt algorithm, or 'GLOBAL+LOCAL'", false,
     [](Problem& p, py::handle v) { p.solver.pipeline = parse_pipeline(as_text(v, "pipeline", "a pipeline name")); }},
    {"seed", "seed of the solvers' random starts (an integer >= 0); default 1", false,
     [](Problem& p, py::handle v) { p.solver.seed = as_seed(v); }},
}};

// Keywords of earlier releases and the row that replaced each: a user who passes one learns the
// new keyword instead of reading the whole list. (minimize took objective keys while the problem
// file's [objective] minimize takes "least_peak": one word, two vocabularies.)
struct RenamedField {
  const char* former;
  const char* current;
};
constexpr std::array<RenamedField, 1> renamed_fields{{{"minimize", "objective"}}};

// Applies keyword values through the table; `evaluate` restricts it to qbal.evaluate's rows.
void apply_fields(Problem& problem, const py::dict& values, bool evaluate) {
  const auto row_of = [&](std::string_view name) {
    return std::find_if(fields.begin(), fields.end(),
                        [&](const Field& f) { return name == f.name && (f.evaluate || !evaluate); });
  };
  for (const auto& [key, value] : values) {
    const auto name = key.cast<std::string>();
    const auto row = row_of(name);
    if (row != fields.end()) {
      row->apply(problem, value);
      continue;
    }
    const std::string typed = py::repr(value).cast<std::string>();
    for (const RenamedField& renamed : renamed_fields)
      if (name == renamed.former && row_of(renamed.current) != fields.end())
        throw InputError(name, typed,
                         fmt::format("{}= instead ({} was renamed): {}", renamed.current, name,
                                     row_of(renamed.current)->doc));
    std::vector<std::string_view> names;
    for (const auto& f : fields)
      if (f.evaluate || !evaluate) names.emplace_back(f.name);
    throw InputError(name, typed,
                     fmt::format("{}: {}", evaluate ? "a keyword of qbal.evaluate" : "a field of qbal.Problem",
                                 fmt::join(names, ", ")));
  }
}

// qbal.Problem(**fields): checked by the library's one validation, validate(const Problem&).
Problem problem_from_fields(const py::kwargs& values) {
  Problem problem;
  problem.name = "qbal.Problem";
  problem.source = "<qbal.Problem>";
  for (const Element el : all_elements)
    if (!values.contains(std::string(element_key(el))))
      throw InputError(std::string(element_key(el)), "missing", "a number, or a pair (lo, hi) for a free range");
  apply_fields(problem, values, false);
  // A held set the objective cannot hold is refused by parse_objective, in the key's words, before this.
  validate(problem);
  return problem;
}

// qbal.evaluate's settings, checked as evaluate() checks them, before any thread starts.
struct EvaluateSettings {
  EvaluationRequest request;
  ShadowModel shadow = ShadowModel::none;
};

EvaluateSettings settings_from(const py::dict& settings) {
  Problem problem;
  problem.window = SunWindow::at(0.0);
  problem.constraints.q_max_C_kg = technology_limit_C_kg;
  apply_fields(problem, settings, true);
  EvaluateSettings out;
  EvaluationRequest& request = out.request;
  request.law_set = problem.law_set;
  request.env = problem.env;
  request.window = problem.window;
  request.q_max_C_kg = problem.constraints.q_max_C_kg;
  out.shadow = problem.shadow;
  validate(request.env);
  validate(request.window);
  validate_q_max(request.q_max_C_kg);
  if (const auto why = shadow_charges_refusal(request.law_set, out.shadow, "shadow='{}'"))
    throw InputError(std::string(problem_keys::model), std::string(to_string(request.law_set)), *why);
  return out;
}

// ---- evaluate: the arrays ----

// The five element arrays (km, -, deg, deg, deg): float64 views of one shape, any strides (the
// Python layer broadcasts them without copying), read in place in C order.
struct ElementArrays {
  std::vector<py::ssize_t> shape;
  std::array<const char*, element_count> data{};
  std::array<std::vector<py::ssize_t>, element_count> strides;
  std::size_t size = 1;

  // The multi-index of flat element k, as it names an element in messages: "[2, 3]".
  std::string index_text(std::size_t k) const {
    if (shape.empty()) return "";
    std::vector<std::size_t> index(shape.size());
    for (std::size_t d = shape.size(); d-- > 0;) {
      const auto extent = static_cast<std::size_t>(shape[d]);
      index[d] = k % extent;
      k /= extent;
    }
    return fmt::format("[{}]", fmt::join(index, ", "));
  }

  // Where flat element k of each array is, and its index along the last axis.
  std::array<const char*, element_count> locate(std::size_t k, std::size_t& column) const {
    std::array<const char*, element_count> at = data;
    column = 0;
    for (std::size_t d = shape.size(); d-- > 0;) {
      const auto extent = static_cast<std::size_t>(shape[d]);
      const auto i = static_cast<py::ssize_t>(k % extent);
      if (d + 1 == shape.size()) column = k % extent;
      k /= extent;
      for (std::size_t j = 0; j < element_count; ++j) at[j] += i * strides[j][d];
    }
    return at;
  }

  // Checks orbit k's elements as given (km, deg), before the conversion to SI, which would show
  // 1.7976931348623157e+308 deg as 1.7976931348623155e+308 and that many km as inf.
  void validate_as_given(std::size_t k) const {
    std::size_t column = 0;
    const std::array<const char*, element_count> at = locate(k, column);
    for (std::size_t j = 0; j < element_count; ++j) {
      double v = 0.0;
      std::memcpy(&v, at[j], sizeof(double));
      validate_element_edge(all_elements[j], v, v);
    }
  }

  // Orbits k0, k0 + 1, ... (C order) in SI, as many as `out` holds, read a row of the last axis
  // at a time. plain[k] says whether orbit k lies in every element's domain (elements.hpp's
  // table, in the units as typed) with its perigee radius at least earth_radius_m: what
  // validate(orbit, env) accepts. validate() formats the values it might report before it checks
  // them, which costs more than the whole secular law, so the batch calls it only where this
  // screen fails, and the error raised is validate()'s own.
  void read(std::size_t k0, std::span<Orbit> out, std::span<bool> plain, double earth_radius_m) const {
    const std::size_t row = shape.empty() ? 1 : static_cast<std::size_t>(shape.back());
    std::array<py::ssize_t, element_count> step{};
    if (!shape.empty())
      for (std::size_t j = 0; j < element_count; ++j) step[j] = strides[j].back();
    for (std::size_t k = 0; k < out.size();) {
      std::size_t column = 0;
      std::array<const char*, element_count> at = locate(k0 + k, column);
      const std::size_t run = std::min(out.size() - k, row - column);
      for (std::size_t r = 0; r < run; ++r, ++k) {
        std::array<double, element_count> v;
        bool inside = true;
        for (std::size_t j = 0; j < element_count; ++j) {
          std::memcpy(&v[j], at[j], sizeof(double));
          at[j] += step[j];
          inside &= element_table[j].domain.contains(v[j]);
        }
        // orbit_from_km_deg's conversions, inline: the call would cost a tenth of the law.
        out[k] = {units::km_to_m(v[0]), v[1], units::deg_to_rad(v[2]), units::deg_to_rad(v[3]),
                  units::deg_to_rad(v[4])};
        plain[k] = inside & (out[k].a_m * (1.0 - out[k].e) >= earth_radius_m);
      }
    }
  }
};

ElementArrays element_arrays(const std::array<py::array_t<double>, element_count>& arrays) {
  ElementArrays in;
  in.shape.assign(arrays[0].shape(), arrays[0].shape() + arrays[0].ndim());
  for (const py::ssize_t extent : in.shape) in.size *= static_cast<std::size_t>(extent);
  for (std::size_t j = 0; j < element_count; ++j) {
    const auto& a = arrays[j];
    if (std::vector<py::ssize_t>(a.shape(), a.shape() + a.ndim()) != in.shape)
      throw InputError(std::string(element_key(all_elements[j])), fmt::format("an array of {} dimensions", a.ndim()),
                       "arrays broadcast to one shape (qbal.evaluate does it)");
    in.data[j] = reinterpret_cast<const char*>(a.data());
    in.strides[j].assign(a.strides(), a.strides() + a.ndim());
  }
  return in;
}

// The outputs, C-contiguous, of the input's shape; shadow_fraction only with a shadow (without
// one it is 0 everywhere, and writing it would slow the secular batch path).
struct EvaluateOutputs {
  py::array_t<double> peak_q_h, peak_q_g, peak_q;
  py::array_t<std::uint8_t> status_q_h, status_q_g, status_q;
  py::array_t<bool> feasible;
  std::optional<py::array_t<double>> shadow_fraction;

  EvaluateOutputs(const std::vector<py::ssize_t>& shape, bool shadow)
      : peak_q_h(shape), peak_q_g(shape), peak_q(shape), status_q_h(shape), status_q_g(shape), status_q(shape),
        feasible(shape) {
    if (shadow) shadow_fraction.emplace(shape);
  }
  // The arrays of `out` (a result of an earlier call, or arrays of the same keys), written in place:
  // in a loop, fresh outputs cost more than the law (first touch of new pages).
  EvaluateOutputs(const py::dict& out, const std::vector<py::ssize_t>& shape, bool shadow)
      : peak_q_h(given<double>(out, "peak_q_h_C_kg", shape)),
        peak_q_g(given<double>(out, "peak_q_g_C_kg", shape)),
        peak_q(given<double>(out, "peak_q_C_kg", shape)),
        status_q_h(given<std::uint8_t>(out, "q_h_status", shape)),
        status_q_g(given<std::uint8_t>(out, "q_g_status", shape)),
        status_q(given<std::uint8_t>(out, "q_status", shape)),
        feasible(given<bool>(out, "feasible", shape)) {
    if (shadow) shadow_fraction = given<double>(out, "shadow_fraction", shape);
  }

  template <class T>
  static py::array_t<T> given(const py::dict& out, const char* key, const std::vector<py::ssize_t>& shape) {
    const std::string field = fmt::format("out['{}']", key);
    if (!out.contains(key))
      throw InputError(field, "missing", "the dict qbal.evaluate returns with the same shadow, or one like it");
    const py::handle value = out[key];
    const std::string allowed = fmt::format("a writeable C-contiguous {} array of shape ({})",
                                            py::str(py::dtype::of<T>()).cast<std::string>(), fmt::join(shape, ", "));
    if (!py::isinstance<py::array_t<T, py::array::c_style>>(value))
      throw InputError(field, py::repr(value.get_type()).cast<std::string>(), allowed);
    auto array = value.cast<py::array_t<T, py::array::c_style>>();
    if (!array.writeable() || std::vector<py::ssize_t>(array.shape(), array.shape() + array.ndim()) != shape)
      throw InputError(field, fmt::format("an array of shape ({})", fmt::join(array.shape(), array.shape() + array.ndim(), ", ")),
                       allowed);
    return array;
  }

  struct Pointers {
    double *q_h, *q_g, *q;
    std::uint8_t *s_h, *s_g, *s;
    bool* feasible;
    double* shadow_fraction;  // null without a shadow

    void write_ok(std::size_t k, const PeakCharges& peaks, double q_max_C_kg) const {
      q_h[k] = peaks.q_h;
      q_g[k] = peaks.q_g;
      q[k] = std::max(peaks.q_h, peaks.q_g);
      s_h[k] = s_g[k] = s[k] = static_cast<std::uint8_t>(ChargeStatus::ok);
      feasible[k] = q[k] <= q_max_C_kg;
    }
    void write(std::size_t k, const PeakBalancingCharges& peaks, double q_max_C_kg) const {
      q_h[k] = value_or_nan(peaks.q_h.q_C_kg);
      q_g[k] = value_or_nan(peaks.q_g.q_C_kg);
      q[k] = value_or_nan(peaks.q.q_C_kg);
      s_h[k] = static_cast<std::uint8_t>(peaks.q_h.status);
      s_g[k] = static_cast<std::uint8_t>(peaks.q_g.status);
      s[k] = static_cast<std::uint8_t>(peaks.q.status);
      feasible[k] = peaks.q.q_C_kg.has_value() && *peaks.q.q_C_kg <= q_max_C_kg;
    }
  };
  Pointers pointers() {
    return {peak_q_h.mutable_data(),   peak_q_g.mutable_data(),   peak_q.mutable_data(),
            status_q_h.mutable_data(), status_q_g.mutable_data(), status_q.mutable_data(),
            feasible.mutable_data(),   shadow_fraction ? shadow_fraction->mutable_data() : nullptr};
  }

  py::dict to_dict() const {
    using namespace py::literals;
    py::dict out("peak_q_h_C_kg"_a = peak_q_h, "peak_q_g_C_kg"_a = peak_q_g, "peak_q_C_kg"_a = peak_q,
                 "q_h_status"_a = status_q_h, "q_g_status"_a = status_q_g, "q_status"_a = status_q,
                 "feasible"_a = feasible);
    if (shadow_fraction) out["shadow_fraction"] = *shadow_fraction;
    return out;
  }
};

// Batch charges at most this large (C/kg, 3e4 times the technology limit) at the default R_c, and
// in proportion to R_c otherwise (a charge is linear in it), are taken as the batch computed them
// where its statuses are ok. A larger one may sit within a few ulp of a threshold, where the
// kernel's trigonometry and the one-orbit path's may classify apart (batch_peak.hpp).
constexpr double batch_charge_limit_C_kg = 1e3;

double ordinary_charge_limit_C_kg(const Environment& env) {
  return batch_charge_limit_C_kg * (env.srp_accel_m_s2 / Environment{}.srp_accel_m_s2);
}

// The kernel's peaks where its statuses are ok and its peaks ordinary; the one-orbit path for the
// rest, so that a singular place or a lack of authority is reported by the library's own
// classification, and a non-finite peak on a regular orbit by its InternalError.
void write_secular_peaks(const EvaluateOutputs::Pointers& out, std::size_t k, const Orbit& orbit,
                         const PeakCharges& batch, ChargeStatus q_h_status, ChargeStatus q_g_status,
                         const EvaluationRequest& request, double ordinary_limit_C_kg) {
  // Written so that a NaN fails it.
  if (q_h_status == ChargeStatus::ok && q_g_status == ChargeStatus::ok && batch.q_h <= ordinary_limit_C_kg &&
      batch.q_g <= ordinary_limit_C_kg) {
    out.write_ok(k, batch, request.q_max_C_kg);
    return;
  }
  out.write(k, peak_balancing_charges(secular_rates(orbit, request.env), orbit, request.env, request.window),
            request.q_max_C_kg);
}

// With a shadow, as `qbal eval --shadow` computes it (shadow_evaluation.hpp): the peaks over the
// window, and the shadow fraction at the window's first date.
void write_shadow_peaks(const EvaluateOutputs::Pointers& out, std::size_t k, const Orbit& orbit,
                        const EvaluateSettings& settings) {
  const EvaluationRequest& request = settings.request;
  const ShadowCharges shadowed = shadow_charges(orbit, request.env, request.window, settings.shadow);
  out.write(k, shadowed.peak, request.q_max_C_kg);
  out.shadow_fraction[k] = shadowed.srp.shadow_fraction;
}

// Orbits per chunk of a worker: the chunk's orbits, charges and statuses (about 260 kB) stay in L2.
constexpr std::size_t chunk_size = 4096;
// Below this many orbits per thread one thread does it all: starting threads would cost more than
// the secular batch saves; the other law sets and the shadow take microseconds (quadrature:
// milliseconds) an orbit.
std::size_t min_orbits_per_thread(const EvaluateSettings& settings) {
  return settings.request.law_set == LawSet::secular && settings.shadow == ShadowModel::none ? 16384 : 16;
}

struct WorkerError {
  std::size_t orbit = std::numeric_limits<std::size_t>::max();
  std::exception_ptr error;
};

// Orbits [begin, end): validated one by one (an InputError names the element), then the secular
// law set through the batch path, a shadow through write_shadow_peaks, the other law sets through
// evaluate() orbit by orbit.
void evaluate_range(const ElementArrays& in, const EvaluateSettings& settings, std::size_t begin, std::size_t end,
                    const EvaluateOutputs::Pointers& out, WorkerError& failure) {
  const EvaluationRequest& request = settings.request;
  const double ordinary_limit_C_kg = ordinary_charge_limit_C_kg(request.env);
  std::vector<Orbit> orbits(std::min(chunk_size, end - begin));
  std::vector<PeakCharges> batch(orbits.size());
  std::vector<ChargeStatus> q_h_status(orbits.size()), q_g_status(orbits.size());
  std::unique_ptr<bool[]> plain(new bool[orbits.size()]);
  std::size_t k = begin;
  // An orbit the screen of read() refused: its elements as given, then the orbit as a whole.
  const auto validate_orbit = [&](std::size_t at, const Orbit& orbit) {
    in.validate_as_given(at);
    validate(orbit, request.env);
  };
  try {
    for (std::size_t start = begin; start < end; start += chunk_size) {
      const std::size_t n = std::min(chunk_size, end - start);
      const std::span<Orbit> chunk(orbits.data(), n);
      in.read(start, chunk, std::span(plain.get(), n), request.env.earth_radius_m);
      if (settings.shadow != ShadowModel::none) {
        for (k = start; k < start + n; ++k) {
          if (!plain[k - start]) validate_orbit(k, chunk[k - start]);
          write_shadow_peaks(out, k, chunk[k - start], settings);
        }
      } else if (request.law_set == LawSet::secular) {
        for (k = start; k < start + n; ++k)
          if (!plain[k - start]) validate_orbit(k, chunk[k - start]);
        secular_peak_charges(chunk, request.env, request.window, std::span(batch.data(), n),
                             std::span(q_h_status.data(), n), std::span(q_g_status.data(), n));
        for (k = start; k < start + n; ++k)
          write_secular_peaks(out, k, chunk[k - start], batch[k - start], q_h_status[k - start],
                              q_g_status[k - start], request, ordinary_limit_C_kg);
      } else {
        EvaluationRequest one = request;
        for (k = start; k < start + n; ++k) {
          if (!plain[k - start]) in.validate_as_given(k);
          one.orbit = chunk[k - start];
          out.write(k, evaluate(one).peak, request.q_max_C_kg);
        }
      }
    }
  } catch (const InputError& error) {
    failure = {k, std::make_exception_ptr(
                      InputError(error.field() + in.index_text(k), error.value(), error.allowed()))};
  } catch (...) {
    failure = {k, std::current_exception()};
  }
}

py::dict evaluate_arrays(const std::array<py::array_t<double>, element_count>& arrays, const py::dict& settings,
                         const std::optional<py::dict>& out_arrays) {
  const EvaluateSettings parsed = settings_from(settings);
  const bool shadow = parsed.shadow != ShadowModel::none;
  const ElementArrays in = element_arrays(arrays);
  EvaluateOutputs outputs =
      out_arrays ? EvaluateOutputs(*out_arrays, in.shape, shadow) : EvaluateOutputs(in.shape, shadow);
  const EvaluateOutputs::Pointers out = outputs.pointers();
  {
    py::gil_scoped_release release;
    const std::size_t threads = thread_count(0, in.size / min_orbits_per_thread(parsed));
    std::vector<WorkerError> failures(threads);
    std::vector<std::thread> workers;
    const std::size_t per_thread = (in.size + threads - 1) / threads;
    const auto range_of = [&](std::size_t t) {
      const std::size_t begin = std::min(in.size, t * per_thread);
      return std::pair{begin, std::min(in.size, begin + per_thread)};
    };
    try {  // a thread that cannot start must not leave the started ones unjoined
      for (std::size_t t = 0; t + 1 < threads; ++t)
        workers.emplace_back([&, t] {
          const auto [begin, end] = range_of(t);
          evaluate_range(in, parsed, begin, end, out, failures[t]);
        });
    } catch (...) {
      for (std::thread& worker : workers) worker.join();
      throw;
    }
    const auto [begin, end] = range_of(threads - 1);
    evaluate_range(in, parsed, begin, end, out, failures[threads - 1]);
    for (std::thread& worker : workers) worker.join();
    // The first element at fault, whatever the thread count.
    const auto first = std::min_element(failures.begin(), failures.end(),
                                        [](const WorkerError& x, const WorkerError& y) { return x.orbit < y.orbit; });
    if (first->error) std::rethrow_exception(first->error);
  }
  return outputs.to_dict();
}

// ---- Problems ----

py::tuple edge_range(const Problem& p, Element el) {
  return py::make_tuple(edge_units_shown(el, p.range(el).lo), edge_units_shown(el, p.range(el).hi));
}

// ---- Summary ----

py::dict constraint_dict(const ConstraintReport& c) {
  py::dict out;
  out["name"] = c.name;
  out["units"] = c.units;
  out["value"] = optional_value(c.value);
  out["limit"] = c.limit;
  out["active"] = c.active;
  out["satisfied"] = c.satisfied;
  return out;
}

py::list constraint_list(const std::vector<ConstraintReport>& constraints) {
  py::list out;
  for (const auto& c : constraints) out.append(constraint_dict(c));
  return out;
}

py::dict summary_dict(const Summary& s) {
  py::dict out;
  out["status"] = std::string(to_string(s.status));
  out["usable"] = s.usable;
  out["feasible"] = s.feasible;
  out["message"] = s.message;
  // Unrounded, as the CLI's JSON: the optimum is data (summary_json.cpp).
  py::dict orbit;
  for (const Element el : all_elements) orbit[py::str(std::string(element_key(el)))] = s.orbit_edge_units[index(el)];
  out["orbit"] = orbit;
  out["objective"] = std::string(objective_key(s.objective));
  out["objective_C_kg"] = optional_value(s.objective_value.q_C_kg);
  out["objective_status"] = std::string(to_string(s.objective_value.status));
  out["peak_q_C_kg"] = optional_value(s.peaks.q.q_C_kg);
  out["peak_q_h_C_kg"] = optional_value(s.peaks.q_h.q_C_kg);
  out["peak_q_g_C_kg"] = optional_value(s.peaks.q_g.q_C_kg);
  out["peak_q_status"] = std::string(to_string(s.peaks.q.status));
  out["peak_q_h_status"] = std::string(to_string(s.peaks.q_h.status));
  out["peak_q_g_status"] = std::string(to_string(s.peaks.q_g.status));
  out["srp_scale_C_kg"] = optional_value(s.srp_scale_C_kg);
  out["srp_drift_vanishes"] = s.srp_drift_vanishes;
  out["runs_agreeing"] = runs_agreeing(s);
  out["constraints"] = constraint_list(s.constraints);
  out["pipeline"] = s.pipeline;
  out["seed"] = s.seed;
  out["evaluations"] = s.evaluations;
  out["gradients"] = std::string(to_string(s.gradients));
  out["wall_time_s"] = s.wall_time_s;
  py::list runs;
  for (const auto& r : s.runs) {
    py::dict run;
    run["stage"] = r.stage;
    run["solver"] = r.solver;
    run["termination"] = std::string(to_string(r.termination));
    run["usable"] = r.usable;
    run["message"] = r.message;
    run["evaluations"] = r.evaluations;
    run["objective_C_kg"] = optional_value(r.objective_C_kg);
    run["meets_perigee"] = r.meets_perigee;
    runs.append(run);
  }
  out["runs"] = runs;
  // As the CLI's JSON (summary_json.cpp): a charge profile has no referee, and says why.
  const bool verified = s.verification.skipped.empty();
  py::dict verification;
  verification["status"] = std::string(verification_status(s.verification));
  verification["model"] = verified ? py::object(py::str(std::string(to_string(s.verification.law_set)))) : py::none();
  verification["objective_C_kg"] = optional_value(s.verification.objective_C_kg);
  verification["difference_C_kg"] = optional_value(s.verification.difference_C_kg);
  verification["relative_difference"] = optional_value(s.verification.relative_difference);
  verification["skipped"] = verified ? py::none() : py::object(py::str(s.verification.skipped));
  out["verification"] = verification;
  return out;
}

OptimizeOptions optimize_options(const std::optional<std::string>& pipeline, const std::optional<std::uint64_t>& seed) {
  OptimizeOptions options;
  if (pipeline) options.pipeline = parse_pipeline(*pipeline);
  options.seed = seed;
  return options;
}

py::dict optimize_problem(const Problem& problem, const std::optional<std::string>& pipeline,
                          const std::optional<std::uint64_t>& seed) {
  Summary summary;
  {
    py::gil_scoped_release release;
    summary = optimize(problem, optimize_options(pipeline, seed));
  }
  return summary_dict(summary);
}

// ---- Maps, regions, limits ----

MapAxis map_axis(const std::string& key, double lo_edge, double hi_edge, std::size_t count, std::string_view field) {
  const Element el = parse_element(key, field);
  return {el, {from_edge_units(el, lo_edge), from_edge_units(el, hi_edge)}, count};
}

py::array_t<double> axis_values(const MapAxis& axis) {
  py::array_t<double> out(static_cast<py::ssize_t>(axis.count));
  for (std::size_t k = 0; k < axis.count; ++k) out.mutable_data()[k] = to_edge_units(axis.element, axis.value(k));
  return out;
}

py::dict map_problem(const Problem& problem, const std::string& x, double x_lo, double x_hi, std::size_t nx,
                     const std::string& y, double y_lo, double y_hi, std::size_t ny) {
  const MapAxis x_axis = map_axis(x, x_lo, x_hi, nx, "x"), y_axis = map_axis(y, y_lo, y_hi, ny, "y");
  FeasibleMap map;
  {
    py::gil_scoped_release release;
    map = feasible_map(problem, x_axis, y_axis);
  }
  const std::vector<py::ssize_t> shape{static_cast<py::ssize_t>(ny), static_cast<py::ssize_t>(nx)};
  py::array_t<double> q(shape), q_h(shape), q_g(shape), objective_peak(shape), margin(shape);
  py::array_t<std::uint8_t> status(shape);
  py::array_t<bool> feasible(shape);
  for (std::size_t k = 0; k < map.cells.size(); ++k) {
    const PointFeasibility& cell = map.cells[k];
    q.mutable_data()[k] = value_or_nan(cell.peak_q_C_kg);
    q_h.mutable_data()[k] = value_or_nan(cell.peak_q_h_C_kg);
    q_g.mutable_data()[k] = value_or_nan(cell.peak_q_g_C_kg);
    objective_peak.mutable_data()[k] = value_or_nan(cell.objective_peak_C_kg);
    margin.mutable_data()[k] = cell.margin;
    status.mutable_data()[k] = static_cast<std::uint8_t>(cell.status);
    feasible.mutable_data()[k] = cell.feasible;
  }
  py::dict out;
  out["x"] = x;
  out["y"] = y;
  out[py::str(x)] = axis_values(map.x);
  out[py::str(y)] = axis_values(map.y);
  out["peak_q_C_kg"] = q;
  out["peak_q_h_C_kg"] = q_h;
  out["peak_q_g_C_kg"] = q_g;
  out["objective_peak_C_kg"] = objective_peak;
  out["margin"] = margin;
  out["status"] = status;
  out["feasible"] = feasible;
  out["reference"] = edge_unit_elements(map.reference);
  return out;
}

py::dict region_problem(const Problem& problem, const std::string& vary, const std::optional<std::pair<double, double>>& range,
                        std::size_t scan_points, double relative_tolerance) {
  const Element el = parse_element(vary, "vary");
  RegionOptions options;
  options.scan_points = scan_points;
  options.relative_tolerance = relative_tolerance;
  FeasibleRegion region;
  {
    py::gil_scoped_release release;
    region = range ? feasible_region(problem, el,
                                     ElementRange{from_edge_units(el, range->first), from_edge_units(el, range->second)},
                                     options)
                   : feasible_region(problem, el, options);
  }
  const std::string key(element_key(el));
  py::list intervals;
  for (const FeasibleInterval& interval : region.intervals) {
    py::dict d;
    d[py::str("lo_" + key)] = to_edge_units(el, interval.lo.value);
    d["lo_kind"] = std::string(to_string(interval.lo.kind));
    d[py::str("hi_" + key)] = to_edge_units(el, interval.hi.value);
    d["hi_kind"] = std::string(to_string(interval.hi.kind));
    intervals.append(d);
  }
  py::dict out;
  out["vary"] = key;
  out["range"] = py::make_tuple(to_edge_units(el, region.range.lo), to_edge_units(el, region.range.hi));
  out["reference"] = edge_unit_elements(region.reference);
  out["intervals"] = intervals;
  return out;
}

py::dict limits_problem(const Problem& problem, double q_lo, double q_hi, std::size_t steps, bool log_spacing,
                        std::size_t samples, const std::optional<std::string>& pipeline,
                        const std::optional<std::uint64_t>& seed) {
  LimitsStudyOptions options;
  options.q_max_C_kg = {q_lo, q_hi, steps, log_spacing};
  options.samples = samples;
  options.optimize = optimize_options(pipeline, seed);
  LimitsStudy study;
  {
    py::gil_scoped_release release;
    study = limits_study(problem, options);
  }
  const auto n = static_cast<py::ssize_t>(study.points.size());
  py::array_t<double> q_max(n), fraction(n), standard_error(n), lower(n), upper(n);
  py::array_t<bool> feasible(n);
  py::list roles;
  for (py::ssize_t k = 0; k < n; ++k) {
    const ChargeLimitPoint& p = study.points[static_cast<std::size_t>(k)];
    q_max.mutable_data()[k] = p.q_max_C_kg;
    feasible.mutable_data()[k] = p.feasible;
    fraction.mutable_data()[k] = p.fraction.fraction;
    standard_error.mutable_data()[k] = p.fraction.standard_error;
    lower.mutable_data()[k] = p.fraction.lower;
    upper.mutable_data()[k] = p.fraction.upper;
    roles.append(std::string(to_string(p.role)));
  }
  using namespace py::literals;
  return py::dict("q_max_C_kg"_a = q_max, "feasible"_a = feasible, "role"_a = roles, "fraction"_a = fraction,
                  "fraction_standard_error"_a = standard_error, "fraction_lower"_a = lower,
                  "fraction_upper"_a = upper, "samples"_a = study.sample.orbits.size(),
                  "seed"_a = study.sample.seed,
                  "least_sampled_peak_C_kg"_a = optional_value(study.least_sampled_peak_C_kg),
                  "sample_beats_optimum"_a = study.sample_beats_optimum, "optimum"_a = summary_dict(study.optimum));
}

template <class Enum, std::size_t N>
py::list enum_names(const std::array<Enum, N>& values) {
  py::list out;
  for (const Enum v : values) out.append(std::string(to_string(v)));
  return out;
}

}  // namespace
}  // namespace qbal

PYBIND11_MODULE(_core, m) {
  using namespace qbal;
  m.doc() = "qbal's C++ library; use the package qbal, not this module.";

  input_error_type = PyErr_NewExceptionWithDoc(
      "qbal.InputError",
      "Input outside the domain of the laws or of a setting. A ValueError with the attributes `field` (the "
      "field or keyword, with the element's index for arrays), `value` (as typed) and `allowed`.",
      PyExc_ValueError, nullptr);
  solver_error_type = PyErr_NewExceptionWithDoc(
      "qbal.SolverError",
      "A solver found no usable orbit (see the attribute `summary`, when there is one) or stopped in a state "
      "the library does not expect.",
      PyExc_RuntimeError, nullptr);
  m.attr("InputError") = py::handle(input_error_type);
  m.attr("SolverError") = py::handle(solver_error_type);
  py::register_exception_translator(&translate);
  m.def("raise_input_error", [](std::string field, std::string value, std::string allowed) {
    throw InputError(std::move(field), std::move(value), std::move(allowed));
  });

  m.attr("charge_status_names") = enum_names(std::array{ChargeStatus::ok, ChargeStatus::circular_orbit,
                                                        ChargeStatus::equatorial_orbit, ChargeStatus::no_authority,
                                                        ChargeStatus::dependent_rates, ChargeStatus::uncertified});
  m.attr("point_status_names") =
      enum_names(std::array{PointStatus::ok, PointStatus::circular_orbit, PointStatus::equatorial_orbit,
                            PointStatus::no_authority, PointStatus::dependent_rates, PointStatus::uncertified,
                            PointStatus::perigee_too_low});
  m.attr("technology_limit_C_kg") = technology_limit_C_kg;
  py::list table;
  for (const auto& f : fields) table.append(py::make_tuple(f.name, f.doc, f.evaluate));
  m.attr("fields") = table;
  m.attr("pipeline_names") = pipeline_names();

  m.def("evaluate", &evaluate_arrays, py::arg("arrays"), py::arg("settings"), py::arg("out"));

  py::class_<Problem>(m, "Problem")
      .def(py::init(&problem_from_fields))
      .def_static("load", [](const std::string& path) { return load_problem(path); })
      .def_static("parse", [](const std::string& text, const std::string& source) { return parse_problem(text, source); })
      .def_readonly("name", &Problem::name)
      .def_readonly("source", &Problem::source)
      .def_property_readonly("model", [](const Problem& p) { return std::string(to_string(p.law_set)); })
      .def_property_readonly("dipole", [](const Problem& p) { return std::string(to_string(p.env.dipole)); })
      .def_property_readonly("srp_accel_m_s2", [](const Problem& p) { return p.env.srp_accel_m_s2; })
      .def_property_readonly("sun_longitude_deg",
                             [](const Problem& p) {
                               return py::make_tuple(degrees_shown(p.window.lo_rad), degrees_shown(p.window.hi_rad));
                             })
      .def("range", [](const Problem& p, const std::string& key) { return edge_range(p, parse_element(key, "element")); })
      .def_property_readonly("objective", [](const Problem& p) { return objective_key(p.objective); })
      .def_property_readonly("shadow", [](const Problem& p) { return std::string(to_string(p.shadow)); })
      .def_property_readonly("q_max_C_kg", [](const Problem& p) { return p.constraints.q_max_C_kg; })
      .def_property_readonly("perigee_altitude_min_km",
                             [](const Problem& p) { return units::m_to_km(p.constraints.perigee_altitude_min_m); })
      .def_property_readonly("pipeline", [](const Problem& p) { return p.solver.pipeline.text; })
      .def_property_readonly("seed", [](const Problem& p) { return p.solver.seed; });

  m.def("optimize", &optimize_problem, py::arg("problem"), py::arg("pipeline"), py::arg("seed"));
  m.def("feasible_map", &map_problem);
  m.def("feasible_region", &region_problem);
  m.def("limits", &limits_problem);
}
