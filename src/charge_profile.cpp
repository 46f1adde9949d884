#include "qbal/charge_profile.hpp"

#include <Eigen/Cholesky>
#include <Eigen/Dense>
#include <unsupported/Eigen/FFT>
#include <algorithm>
#include <boost/math/tools/minima.hpp>
#include <cmath>
#include <complex>
#include <cstdint>
#include <fmt/format.h>
#include <limits>
#include <map>
#include <vector>

#include "qbal/balance.hpp"
#include "qbal/errors.hpp"
#include "qbal/lorentz_gauss_rates.hpp"
#include "qbal/problem.hpp"
#include "qbal/srp_rates.hpp"

namespace qbal {

// ---------------------------------------------------------------------------------------------
// Names

namespace {
std::string_view held_symbol(Element element) { return element_info(element).symbol; }
}  // namespace

HeldSet::HeldSet(std::initializer_list<Element> elements) {
  for (const Element x : elements) held_[index(x)] = true;
}

HeldSet HeldSet::with(Element element) const {
  HeldSet out = *this;
  out.held_[index(element)] = true;
  return out;
}

std::size_t HeldSet::size() const { return static_cast<std::size_t>(std::count(held_.begin(), held_.end(), true)); }

std::vector<Element> HeldSet::elements() const {
  std::vector<Element> out;
  for (const Element x : all_elements)
    if (contains(x)) out.push_back(x);
  return out;
}

std::string HeldSet::to_string(char separator) const {
  std::string out;
  for (const Element x : elements()) {
    if (!out.empty()) out += separator;
    out += held_symbol(x);
  }
  return out;
}

HeldSet held_set_of(std::span<const std::string_view> items, std::string_view field, std::string_view typed,
                    std::string_view allowed) {
  const auto refuse = [&](const std::string& why) {
    return InputError(std::string(field), std::string(typed), fmt::format("{}; {}", allowed, why));
  };
  if (items.empty()) throw refuse("no element");
  HeldSet held;
  for (const std::string_view item : items) {
    const auto match =
        std::find_if(all_elements.begin(), all_elements.end(), [&](Element x) { return held_symbol(x) == item; });
    if (match == all_elements.end()) throw refuse(fmt::format("\"{}\" is not one element", item));
    if (held.contains(*match)) throw refuse(fmt::format("\"{}\" appears twice", item));
    held = held.with(*match);
  }
  return held;
}

HeldSet parse_held_set(std::string_view text, char separator, std::string_view field, std::string_view allowed) {
  std::vector<std::string_view> items;
  for (std::size_t start = 0; start <= text.size();) {
    const std::size_t end = std::min(text.find(separator, start), text.size());
    items.push_back(text.substr(start, end - start));
    start = end + 1;
  }
  if (text.empty()) items.clear();
  return held_set_of(items, field, text, allowed);
}

HeldSet parse_held_set(std::string_view text, std::string_view field) {
  return parse_held_set(text, ',', field, "distinct elements among a, e, i, h, g joined by ',' (e.g. h,g)");
}

std::string_view to_string(ChargeFamily family) {
  switch (family) {
    case ChargeFamily::constant: return "constant";
    case ChargeFamily::switched: return "switched";
  }
  throw InternalError("unknown ChargeFamily value");
}

ChargeFamily parse_charge_family(std::string_view text, std::string_view field) {
  if (text == "constant") return ChargeFamily::constant;
  if (text == "switched") return ChargeFamily::switched;
  throw InputError(std::string(field), std::string(text), "\"constant\" or \"switched\"");
}

std::optional<std::string> charge_family_refusal(const HeldSet& held, ChargeFamily family, ChargeFamilyWords words) {
  if (held.empty()) return "a non-empty set of the elements a, e, i, h, g";
  if (family == ChargeFamily::constant && held.size() != 1)
    return fmt::format("exactly one element {} (a constant charge holds one element; {} holds several)",
                       words.with_constant, words.switched);
  return std::nullopt;
}

std::string_view to_string(ProfileStatus status) {
  switch (status) {
    case ProfileStatus::ok: return "ok";
    case ProfileStatus::circular_orbit: return "circular_orbit";
    case ProfileStatus::equatorial_orbit: return "equatorial_orbit";
    case ProfileStatus::no_authority: return "no_authority";
    case ProfileStatus::energy_momentum: return "energy_momentum";
    case ProfileStatus::dependent_rates: return "dependent_rates";
    case ProfileStatus::uncertified: return "uncertified";
  }
  throw InternalError("unknown ProfileStatus value");
}

double ChargeProfile::charge_C_kg(double mean_anomaly_rad) const {
  if (status != ProfileStatus::ok)
    throw InternalError("charge_C_kg asked of a profile with status " + std::string(to_string(status)));
  const double m = mean_anomaly_rad - units::two_pi * std::floor(mean_anomaly_rad / units::two_pi);
  const auto passed = std::upper_bound(switch_mean_anomalies_rad.begin(), switch_mean_anomalies_rad.end(), m) -
                      switch_mean_anomalies_rad.begin();
  return (passed % 2 == 0 ? sign_at_perigee : -sign_at_perigee) * peak_C_kg;
}

// ---------------------------------------------------------------------------------------------
// The rates per unit charge as trigonometric series in the eccentric anomaly E

namespace {

using Eigen::MatrixXd;
using Eigen::VectorXd;

// The fit starts coarse (the rates of orbits near circular need few harmonics, and the fit is most
// of a profile's cost) and doubles until its upper half of harmonics has converged; phi reads the
// signs of v . y' on a table of no fewer than sign_grid_min_samples points (HeldRows), whatever
// the fit needed.
constexpr int min_samples = 32;
constexpr int sign_grid_min_samples = 128;
constexpr int max_samples = 4096;
// A series is accepted when its upper half of harmonics is below this fraction of its scale
// (coefficient_scales): the rates are analytic in E, so the coefficients fall geometrically and
// those aliased beyond the table are far smaller still.
constexpr double series_tail = 1e-14;
// Certificate bounds of a switched solve: the target, met by most solves, and what the solver
// accepts. Where the held equations nearly cancel (|<sign(u.Gamma) Gamma>| far below the rates'
// own size) the gap is measured to no better than its round-off, a few 1e-9; a solve is refused
// (InternalError) only beyond 1e-6, which no correct solve reaches.
constexpr double max_equation_residual = 1e-10;
constexpr double max_duality_gap = 1e-9;
constexpr double refused_duality_gap = 1e-6;

// y_x(E) = Gamma_x(E) (1 - e cos E), so that <X> = (1/2 pi) integral of X(E) (1 - e cos E) dE
// becomes a plain integral over E. Stored as samples at E_j = 2 pi j / n and as the coefficients
// of y_x(E) = c_0 + sum_{m=1}^{harmonics} (c_m cos mE + s_m sin mE), whose integrals are exact.
struct RateSeries {
  int samples = 0;
  int harmonics = 0;
  std::array<std::vector<double>, element_count> values;  // y_x(E_j), as sampled
  std::array<std::vector<double>, element_count> cos_coeff, sin_coeff;
};

// cos mE and sin mE for m = 0..harmonics, by rotation (one sincos).
void harmonics_at(double ecc_anomaly, int harmonics, std::vector<double>& c, std::vector<double>& s) {
  c.resize(static_cast<std::size_t>(harmonics) + 1);
  s.resize(c.size());
  const double c1 = std::cos(ecc_anomaly), s1 = std::sin(ecc_anomaly);
  c[0] = 1.0;
  s[0] = 0.0;
  for (std::size_t m = 1; m < c.size(); ++m) {
    c[m] = c[m - 1] * c1 - s[m - 1] * s1;
    s[m] = s[m - 1] * c1 + c[m - 1] * s1;
  }
}

// The discrete Fourier transform of the samples as a direct sum (an FFT's other round-off tipped
// nearly dependent held sets, a and i at e near 0, from certified to uncertified). The table
// index m j mod n is carried along, not divided out: the division was most of a profile's cost.
// The ten sums of one harmonic run side by side, each in its own order, so that none waits on
// the addition before it.
void fit_coefficients(RateSeries& series) {
  const int n = series.samples, h = series.harmonics;
  const auto size = static_cast<std::size_t>(n);
  // cos and sin of 2 pi k / n, made once per thread for each table size.
  thread_local std::map<int, std::pair<std::vector<double>, std::vector<double>>> tables;
  auto table = tables.find(n);
  if (table == tables.end()) {
    std::vector<double> cos_k(size), sin_k(size);
    for (int k = 0; k < n; ++k) {
      cos_k[static_cast<std::size_t>(k)] = std::cos(units::two_pi * k / n);
      sin_k[static_cast<std::size_t>(k)] = std::sin(units::two_pi * k / n);
    }
    table = tables.emplace(n, std::pair{std::move(cos_k), std::move(sin_k)}).first;
  }
  const std::vector<double>& cos_table = table->second.first;
  const std::vector<double>& sin_table = table->second.second;
  for (const Element x : all_elements) {
    series.cos_coeff[index(x)].assign(static_cast<std::size_t>(h) + 1, 0.0);
    series.sin_coeff[index(x)].assign(static_cast<std::size_t>(h) + 1, 0.0);
  }
  for (std::size_t m = 0; m <= static_cast<std::size_t>(h); ++m) {
    std::array<double, element_count> sum_c{}, sum_s{};
    for (std::size_t j = 0, k = 0; j < size; ++j, k = k + m >= size ? k + m - size : k + m) {
      const double c = cos_table[k], s = sin_table[k];
      for (std::size_t x = 0; x < element_count; ++x) {
        sum_c[x] += series.values[x][j] * c;
        sum_s[x] += series.values[x][j] * s;
      }
    }
    // The mean and the Nyquist term carry weight 1/n, the others 2/n.
    const double weight = (m == 0 || m == static_cast<std::size_t>(h)) ? 1.0 / n : 2.0 / n;
    for (std::size_t x = 0; x < element_count; ++x) {
      series.cos_coeff[x][m] = weight * sum_c[x];
      series.sin_coeff[x][m] = (m == static_cast<std::size_t>(h)) ? 0.0 : weight * sum_s[x];
    }
  }
}

// Eigen's FFT keeps the twiddle factors of each size it has done: one per thread, so that the
// tables of 128 to 4096 samples are set up once, not at each orbit.
Eigen::FFT<double>& thread_fft() {
  thread_local Eigen::FFT<double> fft;
  return fft;
}

// y_x and dy_x/dE at E_j = 2 pi j / samples from the (cut) series, Re sum_m (c_m - i s_m)
// e^{i m E_j} and Re sum_m m (s_m + i c_m) e^{i m E_j}: one inverse FFT each. Taken from the
// series, not the samples, so that the signs phi reads on the grid and the roots it finds on the
// series are those of one function.
struct GridValues {
  std::vector<double> values, slopes;
};
GridValues grid_from_series(const RateSeries& series, Element x, std::size_t samples) {
  const std::size_t n = samples;
  const std::vector<double>& cc = series.cos_coeff[index(x)];
  const std::vector<double>& sc = series.sin_coeff[index(x)];
  std::vector<std::complex<double>> spectrum(n), at_samples;
  GridValues out;
  for (const bool slope : {false, true}) {
    std::fill(spectrum.begin(), spectrum.end(), std::complex<double>{});
    for (std::size_t m = slope ? 1 : 0; m < cc.size(); ++m) {
      const auto order = static_cast<double>(m);
      spectrum[m] = slope ? std::complex<double>{order * sc[m], order * cc[m]} : std::complex<double>{cc[m], -sc[m]};
    }
    thread_fft().inv(at_samples, spectrum);  // scaled by 1/n
    std::vector<double>& to = slope ? out.slopes : out.values;
    to.resize(n);
    for (std::size_t j = 0; j < n; ++j) to[j] = static_cast<double>(n) * at_samples[j].real();
  }
  return out;
}

// Where a's Lorentz rate (proportional to omega_E) is below this fraction of the rates it is
// computed from, it cannot be told from their rounding, about 2 eps of them (F . v cancels v x B
// exactly, a sum in floating point does not): the series of a is then set to zero, so that a held
// a reads as unholdable (no_authority, dependent_rates) rather than solved against noise. At the
// Earth's rotation only orbits within a hair of circular and equatorial come near it.
constexpr double a_rate_noise_floor = 1e3 * std::numeric_limits<double>::epsilon();

double largest_coefficient(const RateSeries& series, Element x) {
  const std::vector<double>& cc = series.cos_coeff[index(x)];
  const std::vector<double>& sc = series.sin_coeff[index(x)];
  double out = 0.0;
  for (std::size_t m = 0; m < cc.size(); ++m) out = std::max(out, std::abs(cc[m]) + std::abs(sc[m]));
  return out;
}

// The size of the rates a's is computed from, in a's units: a times e's or i's, which carry no
// 1/e or 1/sin i factor.
double a_rate_reference(const RateSeries& series, double a_m) {
  return a_m * std::max(largest_coefficient(series, Element::e), largest_coefficient(series, Element::i));
}

bool a_rate_is_noise(const RateSeries& series, double a_m) {
  return !(largest_coefficient(series, Element::a) > a_rate_noise_floor * a_rate_reference(series, a_m));
}

// Each element's largest coefficient, the size its series is judged against; a's no less than
// a_rate_reference: where omega_E / n is tiny, a's rate is mostly rounding noise of that size, and
// a tail measured against a's own size could never fall.
std::array<double, element_count> coefficient_scales(const RateSeries& series, double a_m) {
  std::array<double, element_count> scale{};
  for (const Element x : all_elements) scale[index(x)] = largest_coefficient(series, x);
  scale[index(Element::a)] = std::max(scale[index(Element::a)], a_rate_reference(series, a_m));
  return scale;
}

// `a_is_noise`: a's series is to be set to zero, so its tail does not count.
bool converged(const RateSeries& series, const std::array<double, element_count>& scale, bool a_is_noise) {
  for (const Element x : all_elements) {
    if (a_is_noise && x == Element::a) continue;
    const std::vector<double>& cc = series.cos_coeff[index(x)];
    const std::vector<double>& sc = series.sin_coeff[index(x)];
    double tail = 0.0;
    for (std::size_t m = cc.size() / 2 + 1; m < cc.size(); ++m) tail = std::max(tail, std::abs(cc[m]) + std::abs(sc[m]));
    if (!(tail <= series_tail * scale[index(x)])) return false;
  }
  return true;
}

// Doubles the table until every element's series has converged; each doubling reuses the
// samples already taken (they are the even ones of the finer table).
RateSeries rate_series(const Orbit& orbit, const Environment& env) {
  const PerifocalFrame<double> frame = perifocal_frame(orbit);
  RateSeries series;
  const auto sample = [&](double ecc_anomaly, std::size_t j) {
    const ElementRates rates = lorentz_gauss_rates_at_eccentric_anomaly(orbit, frame, env, ecc_anomaly);
    const double weight = 1.0 - orbit.e * std::cos(ecc_anomaly);
    for (const Element x : all_elements) series.values[index(x)][j] = rates[x] * weight;
  };
  for (int n = min_samples;; n *= 2) {
    std::array<std::vector<double>, element_count> coarse = series.values;
    for (auto& v : series.values) v.assign(static_cast<std::size_t>(n), 0.0);
    for (int j = 0; j < n; ++j) {
      const auto ju = static_cast<std::size_t>(j);
      if (series.samples > 0 && j % 2 == 0) {
        for (const Element x : all_elements) series.values[index(x)][ju] = coarse[index(x)][ju / 2];
      } else {
        sample(units::two_pi * j / n, ju);
      }
    }
    series.samples = n;
    series.harmonics = n / 2;
    fit_coefficients(series);
    const bool a_is_noise = a_rate_is_noise(series, orbit.a_m);
    const std::array<double, element_count> scale = coefficient_scales(series, orbit.a_m);
    if (converged(series, scale, a_is_noise)) {
      // Only now: the samples of a level are the next level's even ones.
      if (a_is_noise)
        for (auto* part : {&series.values, &series.cos_coeff, &series.sin_coeff})
          std::fill((*part)[index(Element::a)].begin(), (*part)[index(Element::a)].end(), 0.0);
      return series;
    }
    if (n >= max_samples)
      throw InternalError("the rates per unit charge of this orbit need more than " + std::to_string(max_samples) +
                          " samples per orbit (e = " + format_number(orbit.e) + ")");
  }
}

// Where each rate's harmonics are cut (keep_harmonics_above): every evaluation of phi pays for
// each harmonic kept, and at small e the coefficients fall so fast that most of the table is
// rounding. The samples' rounding leaves every coefficient near 1e-16 of its element's largest,
// so a cut at 1e-15 keeps 7 harmonics at e = 0.001 and 13 at e = 0.05, where one at 1e-17 kept
// the whole table (64 harmonics of 128 samples, when the fit started there). The cut changes each
// rate by about 1e-15 of itself, which the certificate sees through the held rows' conditioning:
// sets whose Gram matrix has an eigenvalue ratio below cut_series_conditioning take 1e-17 instead
// (a, i, h and g held at e = 0.0015 near GSO, nearly dependent, failed its certificate with the
// coarser cut), which seldom drops a harmonic. phi's sign grid is made from the cut series either
// way. The held rows' scales and Gram matrix come from the samples before the cut, 1e-15 away.
constexpr double series_cut = 1e-15;
constexpr double series_cut_near_dependent = 1e-17;
constexpr double cut_series_conditioning = 1e-4;

// Drops the harmonics above the last one of any element that exceeds relative_cut of that
// element's largest coefficient.
void keep_harmonics_above(RateSeries& series, double relative_cut, double a_m) {
  const std::array<double, element_count> scale = coefficient_scales(series, a_m);
  std::size_t needed = 1;
  for (const Element x : all_elements) {
    const std::vector<double>& cc = series.cos_coeff[index(x)];
    const std::vector<double>& sc = series.sin_coeff[index(x)];
    for (std::size_t m = cc.size(); m-- > needed;)
      if (std::abs(cc[m]) + std::abs(sc[m]) > relative_cut * scale[index(x)]) {
        needed = m;
        break;
      }
  }
  if (needed >= static_cast<std::size_t>(series.harmonics)) return;
  series.harmonics = static_cast<int>(needed);
  for (const Element x : all_elements) {
    series.cos_coeff[index(x)].resize(needed + 1);
    series.sin_coeff[index(x)].resize(needed + 1);
  }
}

// ---------------------------------------------------------------------------------------------
// phi(v) = <|v . y'|> over the held elements, with y' = y / scale (each held row of unit rms)

// Vectors and matrices over the held elements, at most five: on the stack, not the heap (phi
// makes several at each evaluation).
using HeldVector = Eigen::Matrix<double, Eigen::Dynamic, 1, 0, element_count, 1>;
using HeldMatrix = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, element_count, element_count>;

struct HeldRows {
  std::vector<Element> elements;
  VectorXd scale;     // rms of y_x over the samples
  VectorXd mean_abs;  // mean of |y'_x| over the samples (the size of one equation, for its residual)
  // Each held y_x and its slope on a grid of E (grid_from_series), where phi brackets the zeros of
  // v . y' and, from the slopes, sees a sign change that begins and ends between two points;
  // indexed by element, empty for those not held.
  std::size_t grid_samples = 0;
  std::array<std::vector<double>, element_count> grid_values, grid_slopes;
};

struct PhiEvaluation {
  double phi = 0.0;
  HeldVector grad;                                    // <sign(v.y') y'>, held
  HeldMatrix hessian;                                 // sum over zeros of y' y'^T / (pi |p'|)
  std::vector<double> zeros_E;                        // ascending, in [0, 2 pi)
  std::vector<double> sign_after;                     // of v.y' on the arc after each zero
  double sign_at_perigee = 1.0;
};

// Whether a positive function with values f0, f1 and slopes d0, d1 (per unit of the interval) at
// the ends of an interval can reach zero inside it: the cubic Hermite interpolant, whose error on
// these smooth rates is far below the margin, comes within a tenth of the larger end value of it.
// Screens out the many minima of |p| that stay far from zero before any search.
bool may_dip_through_zero(double f0, double d0, double f1, double d1) {
  double lowest = std::min(f0, f1);
  for (int k = 1; k < 16; ++k) {
    const double t = k / 16.0, t2 = t * t, t3 = t2 * t;
    const double value =
        (2 * t3 - 3 * t2 + 1) * f0 + (t3 - 2 * t2 + t) * d0 + (-2 * t3 + 3 * t2) * f1 + (t3 - t2) * d1;
    lowest = std::min(lowest, value);
  }
  return lowest < 0.1 * std::max(f0, f1);
}

// Where in [0, 1] that cubic interpolant has its extremum between the ends (the root of its
// derivative where the slope turns from d0's sign), 0.5 where it has none.
double hermite_extremum(double f0, double d0, double f1, double d1) {
  // The derivative is a t^2 + b t + c with these coefficients.
  const double a = 6.0 * (f0 - f1) + 3.0 * (d0 + d1), b = 6.0 * (f1 - f0) - 4.0 * d0 - 2.0 * d1, c = d0;
  const auto slope = [&](double t) { return (a * t + b) * t + c; };
  if (!((slope(0.0) > 0.0) != (slope(1.0) > 0.0))) return 0.5;
  double lo = 0.0, hi = 1.0;
  for (int halving = 0; halving < 40; ++halving) {
    const double mid = 0.5 * (lo + hi);
    if ((slope(mid) > 0.0) == (slope(0.0) > 0.0)) lo = mid; else hi = mid;
  }
  return 0.5 * (lo + hi);
}

// p(E) = sum_m c_m cos mE + s_m sin mE with its first three derivatives, the harmonics by rotation
// from one sincos and never stored.
struct SeriesPoint {
  double value = 0.0, slope = 0.0, curvature = 0.0, third = 0.0;
};
SeriesPoint series_point(const std::vector<double>& cos_coeff, const std::vector<double>& sin_coeff,
                         double ecc_anomaly) {
  const double c1 = std::cos(ecc_anomaly), s1 = std::sin(ecc_anomaly);
  double cm = 1.0, sm = 0.0;
  SeriesPoint out{cos_coeff[0]};
  for (std::size_t m = 1; m < cos_coeff.size(); ++m) {
    const double next = cm * c1 - sm * s1;
    sm = sm * c1 + cm * s1;
    cm = next;
    const double even = cos_coeff[m] * cm + sin_coeff[m] * sm, odd = sin_coeff[m] * cm - cos_coeff[m] * sm;
    const auto order = static_cast<double>(m);
    out.value += even;
    out.slope += order * odd;
    out.curvature -= order * order * even;
    out.third -= order * order * order * odd;
  }
  return out;
}

// A function's value and first two derivatives at a point; curvature 0 where it is not known.
struct ValueAndSlope {
  double value = 0.0, slope = 0.0, curvature = 0.0;
};

// When bracketed_root stops: after a step below `step` (relative to max(1, |x|)), or at a value
// of f within `value` of zero.
struct RootStop {
  double step = 1e-12;
  double value = 0.0;
};

// The root of f in [lo, hi], where f's values there, f_lo and f_hi (known to the caller, who
// bracketed the root with them), differ in sign: from the chord's root, Halley's method where f
// gives its curvature (Newton's where not), kept inside the shrinking bracket by bisection. Where
// the ends' values share a sign (a root at an end, within round-off), the end nearer to zero.
template <class F>
double bracketed_root(const F& f, double lo, double hi, double f_lo, double f_hi, RootStop stop = {}) {
  if (f_lo == 0.0 || (f_lo > 0.0) == (f_hi > 0.0)) return std::abs(f_lo) <= std::abs(f_hi) ? lo : hi;
  const bool rising = f_lo < 0.0;
  double x = lo - f_lo * (hi - lo) / (f_hi - f_lo);
  for (int iteration = 0; iteration < 100; ++iteration) {
    const ValueAndSlope at = f(x);
    if (std::abs(at.value) <= stop.value) return x;
    if ((at.value < 0.0) == rising) lo = x; else hi = x;
    const double newton_step = at.value / at.slope;
    // Halley's correction of Newton's step, taken only where it is a small one (near the root).
    const double correction = 1.0 - 0.5 * newton_step * at.curvature / at.slope;
    const bool halley = at.curvature != 0.0 && correction > 0.5 && correction < 2.0;
    const double step = halley ? newton_step / correction : newton_step;
    const double next_guess = x - step;
    const bool inside = next_guess >= lo && next_guess <= hi;  // false also where the slope is 0
    // The error after a step of d is of order d^2 (Newton) or d^3 (Halley): after a step of 1e-12
    // the next would be below round-off. Halley's method is not trusted to stop sooner: at 1e-9 a
    // nearly dependent set (a, i, h, g at e = 0.0015 near GSO) failed its certificate, the zeros
    // it left no longer precise enough for phi's gradient there. Only inside the bracket: a step
    // out of it heads for another zero.
    const double scale = std::max(1.0, std::abs(x));
    if (inside && std::abs(step) <= stop.step * scale) return next_guess;
    const double next = inside && next_guess != lo && next_guess != hi ? next_guess : 0.5 * (lo + hi);
    if (hi - lo <= 4.0 * std::numeric_limits<double>::epsilon() * scale) return next;
    x = next;
  }
  return x;
}

// The listed elements' y_x and primitives Y_x(E) = c_0 E + sum (c_m sin mE - s_m cos mE) / m at
// one eccentric anomaly, from one rotation of the harmonics (c, sn: scratch); phi needs the held
// elements only, a profile's output all five.
struct SeriesAtAnomaly {
  std::array<double, element_count> value{}, primitive{};
};
SeriesAtAnomaly series_at_anomaly(const RateSeries& s, std::span<const Element> elements, double ecc_anomaly,
                                  std::vector<double>& c, std::vector<double>& sn) {
  harmonics_at(ecc_anomaly, s.harmonics, c, sn);
  SeriesAtAnomaly out;
  for (const Element x : elements) {
    const std::vector<double>& cc = s.cos_coeff[index(x)];
    const std::vector<double>& sc = s.sin_coeff[index(x)];
    double y = cc[0], big_y = cc[0] * ecc_anomaly;
    for (std::size_t m = 1; m < cc.size(); ++m) {
      y += cc[m] * c[m] + sc[m] * sn[m];
      big_y += (cc[m] * sn[m] - sc[m] * c[m]) / static_cast<double>(m);
    }
    out.value[index(x)] = y;
    out.primitive[index(x)] = big_y;
  }
  return out;
}

// <sign y_x> for each listed element (the others 0): the time average of y_x times a sign that is
// sign_after[z] on the arc after zeros_E[z] (ascending, in [0, 2 pi)), or sign_at_perigee all
// orbit without zeros; exact from the primitives at the zeros.
std::array<double, element_count> signed_mean(const RateSeries& s, std::span<const Element> elements,
                                              std::span<const SeriesAtAnomaly> at_zeros,
                                              std::span<const double> sign_after, double sign_at_perigee) {
  std::array<double, element_count> integral{};  // over one turn of E
  if (at_zeros.empty()) {
    for (const Element x : elements) integral[index(x)] = sign_at_perigee * units::two_pi * s.cos_coeff[index(x)][0];
  }
  for (std::size_t z = 0; z < at_zeros.size(); ++z) {
    const std::size_t z_next = z + 1 == at_zeros.size() ? 0 : z + 1;
    const double wrap = z_next == 0 ? units::two_pi : 0.0;
    for (const Element x : elements) {
      const double end = at_zeros[z_next].primitive[index(x)] + wrap * s.cos_coeff[index(x)][0];
      integral[index(x)] += sign_after[z] * (end - at_zeros[z].primitive[index(x)]);
    }
  }
  std::array<double, element_count> out{};
  for (const Element x : elements) out[index(x)] = integral[index(x)] / units::two_pi;
  return out;
}

// The same for the sign pattern of v . y' that a phi evaluation found, on any series (that of a
// nearby orbit, for a gradient).
std::array<double, element_count> signed_mean(const RateSeries& s, std::span<const Element> elements,
                                              const PhiEvaluation& signs) {
  std::vector<SeriesAtAnomaly> at_zeros(signs.zeros_E.size());
  std::vector<double> c, sn;
  for (std::size_t z = 0; z < at_zeros.size(); ++z) at_zeros[z] = series_at_anomaly(s, elements, signs.zeros_E[z], c, sn);
  return signed_mean(s, elements, at_zeros, signs.sign_after, signs.sign_at_perigee);
}

// The fraction of the orbit, in time (mean anomaly), where v . y' > 0.
double fraction_positive(const PhiEvaluation& signs, double e) {
  const std::size_t zc = signs.zeros_E.size();
  if (zc == 0) return signs.sign_at_perigee > 0.0 ? 1.0 : 0.0;
  double out = 0.0;
  for (std::size_t z = 0; z < zc; ++z) {
    if (signs.sign_after[z] < 0.0) continue;
    const std::size_t z_next = z + 1 == zc ? 0 : z + 1;
    const double from = signs.zeros_E[z], to = signs.zeros_E[z_next] + (z_next == 0 ? units::two_pi : 0.0);
    out += ((to - e * std::sin(to)) - (from - e * std::sin(from))) / units::two_pi;
  }
  return out;
}

class PhiEvaluator {
 public:
  PhiEvaluator(const RateSeries& series, const HeldRows& rows) : series_(series), rows_(rows) {}

  PhiEvaluation operator()(const VectorXd& v) const {
    const RateSeries& s = series_;
    const auto k = static_cast<Eigen::Index>(rows_.elements.size());
    const std::size_t nh = static_cast<std::size_t>(s.harmonics) + 1;
    // The held rows of two per-element tables combined with the weights v_r / scale_r.
    const auto combine = [&](const auto& first, const auto& second, std::size_t count, std::vector<double>& out_first,
                             std::vector<double>& out_second) {
      out_first.assign(count, 0.0);
      out_second.assign(count, 0.0);
      for (Eigen::Index r = 0; r < k; ++r) {
        const std::size_t x = index(rows_.elements[static_cast<std::size_t>(r)]);
        const double w = v[r] / rows_.scale[r];
        for (std::size_t m = 0; m < count; ++m) {
          out_first[m] += w * first[x][m];
          out_second[m] += w * second[x][m];
        }
      }
    };
    // The combined series p(E) = v . y'(E).
    std::vector<double>& pc = scratch_.pc;
    std::vector<double>& ps = scratch_.ps;
    combine(s.cos_coeff, s.sin_coeff, nh, pc, ps);
    // p with its slope and curvature, and p' with its own: what Halley's method needs for a zero of either.
    const auto p_at = [&](double ecc_anomaly) {
      const SeriesPoint at = series_point(pc, ps, ecc_anomaly);
      return ValueAndSlope{at.value, at.slope, at.curvature};
    };
    const auto slope_at = [&](double ecc_anomaly) {
      const SeriesPoint at = series_point(pc, ps, ecc_anomaly);
      return ValueAndSlope{at.slope, at.curvature, at.third};
    };
    const std::size_t n = rows_.grid_samples;
    std::vector<double>& grid = scratch_.grid;
    std::vector<double>& grid_slope = scratch_.grid_slope;
    combine(rows_.grid_values, rows_.grid_slopes, n, grid, grid_slope);
    const auto sign_of = [](double value) { return value >= 0.0 ? 1.0 : -1.0; };

    PhiEvaluation out;
    out.grad = HeldVector::Zero(k);
    out.hessian = HeldMatrix::Zero(k, k);
    out.sign_at_perigee = sign_of(grid[0]);
    const double step = units::two_pi / static_cast<double>(n);
    const auto add_zero = [&](double zero, double sign) {
      out.zeros_E.push_back(zero >= units::two_pi ? zero - units::two_pi : zero);
      out.sign_after.push_back(sign);
    };
    for (std::size_t j = 0; j < n; ++j) {
      const std::size_t next = j + 1 == n ? 0 : j + 1;  // not (j + 1) % n: a division in phi's hottest loop
      const double lo = step * static_cast<double>(j), hi = lo + step;
      const double sign = sign_of(grid[j]);
      if (sign != sign_of(grid[next])) {
        add_zero(bracketed_root(p_at, lo, hi, grid[j], grid[next]), sign_of(grid[next]));
      } else if (sign * grid_slope[j] < 0.0 && sign * grid_slope[next] > 0.0 &&
                 may_dip_through_zero(sign * grid[j], sign * grid_slope[j] * step, sign * grid[next],
                                      sign * grid_slope[next] * step)) {
        // |p| has a minimum between the samples: it may dip through zero and back.
        const double extremum = bracketed_root(slope_at, lo, hi, grid_slope[j], grid_slope[next]);
        const double at_extremum = p_at(extremum).value;
        if (sign * at_extremum < 0.0) {
          add_zero(bracketed_root(p_at, lo, extremum, grid[j], at_extremum), -sign);
          add_zero(bracketed_root(p_at, extremum, hi, at_extremum, grid[next]), sign);
        }
      }
    }
    // A zero found in the last bracket may have wrapped to the front.
    if (out.zeros_E.size() > 1 && out.zeros_E.back() < out.zeros_E.front()) {
      std::rotate(out.zeros_E.rbegin(), out.zeros_E.rbegin() + 1, out.zeros_E.rend());
      std::rotate(out.sign_after.rbegin(), out.sign_after.rbegin() + 1, out.sign_after.rend());
    }

    const std::size_t zc = out.zeros_E.size();
    std::vector<SeriesAtAnomaly>& at_zeros = scratch_.at_zeros;
    at_zeros.resize(zc);
    std::vector<double>& c = scratch_.c;
    std::vector<double>& sn = scratch_.sn;
    for (std::size_t z = 0; z < zc; ++z) {
      at_zeros[z] = series_at_anomaly(s, rows_.elements, out.zeros_E[z], c, sn);
      double slope = 0.0;
      for (std::size_t m = 1; m < nh; ++m) slope += static_cast<double>(m) * (ps[m] * c[m] - pc[m] * sn[m]);
      HeldVector held_value(k);
      for (Eigen::Index r = 0; r < k; ++r)
        held_value[r] = at_zeros[z].value[index(rows_.elements[static_cast<std::size_t>(r)])] / rows_.scale[r];
      if (slope != 0.0) out.hessian += held_value * held_value.transpose() / (units::pi * std::abs(slope));
    }
    const std::array<double, element_count> mean =
        signed_mean(s, rows_.elements, at_zeros, out.sign_after, out.sign_at_perigee);
    for (Eigen::Index r = 0; r < k; ++r)
      out.grad[r] = mean[index(rows_.elements[static_cast<std::size_t>(r)])] / rows_.scale[r];
    // phi is homogeneous of degree one, so v . grad phi = phi exactly.
    out.phi = v.dot(out.grad);
    return out;
  }

 private:
  const RateSeries& series_;
  const HeldRows& rows_;
  // Reused by each evaluation, so that phi allocates only what it returns.
  struct Scratch {
    std::vector<double> pc, ps, grid, grid_slope, c, sn;
    std::vector<SeriesAtAnomaly> at_zeros;
  };
  mutable Scratch scratch_;
};

// Minimizes phi on the plane v . b = 1 by Newton steps in the plane (v = v0 + Z w, Z a basis of
// b's orthogonal complement), each safeguarded by an Armijo backtracking line search; where the
// reduced Hessian is not positive definite (no zeros yet, or too few), a scaled gradient step.
// Two held elements make the plane a line, searched by minimize_phi_on_line instead.
struct NewtonResult {
  VectorXd v;
  PhiEvaluation at_v;
  int iterations = 0;  // Newton iterations; on a line (minimize_phi_on_line), phi evaluations after the first
};

// phi is convex along the line v0 + w z, so its minimum is the root of the derivative d(w) =
// z . grad phi: bracketed where d changes sign (steps from w = 0 that grow fourfold), then found
// by Newton's method on d, its slope z^T H z, kept inside the bracket by bisection, until d is
// within round-off of phi's sums of zero (minimize_phi's test) or no step is left. The minimum
// often sits on a near-tangent pair of zeros, where phi is nearly kinked: there d's slope is
// huge, so a stop after a small step (1e-12) left a residual of 4e-8 in the held equations; and
// away from it phi's Hessian is tiny, so minimize_phi's backtracked Newton steps overshot a
// millionfold and were halved twenty times each, 59 phi a solve in the optimizer.
NewtonResult minimize_phi_on_line(const PhiEvaluator& phi, const VectorXd& z, NewtonResult out) {
  const VectorXd v0 = out.v;
  PhiEvaluation last = out.at_v;
  double last_w = 0.0;
  const auto derivative = [&](double w) {
    if (w != last_w) {
      last = phi(v0 + w * z);
      last_w = w;
      ++out.iterations;
    }
    return ValueAndSlope{z.dot(last.grad), z.dot(last.hessian * z)};
  };
  const ValueAndSlope at_0 = derivative(0.0);
  // Converged: the gradient is normal to the line to within round-off of phi's sums.
  if (std::abs(at_0.value) <= 1e-13 * out.at_v.grad.norm()) return out;
  const double direction = at_0.value > 0.0 ? -1.0 : 1.0;
  const double newton = at_0.slope > 0.0 ? std::abs(at_0.value / at_0.slope) : std::numeric_limits<double>::infinity();
  double step = std::min(newton, 0.25 * v0.norm());
  double near = 0.0, near_value = at_0.value, far = direction * step, far_value = derivative(far).value;
  for (int growth = 0; (far_value > 0.0) == (at_0.value > 0.0) && growth < 60; ++growth) {
    near = far;
    near_value = far_value;
    step *= 4.0;
    far = direction * step;
    far_value = derivative(far).value;
  }
  if ((far_value > 0.0) == (at_0.value > 0.0)) return out;  // no minimum found along the line: the caller's certificate judges
  const RootStop stop{4.0 * std::numeric_limits<double>::epsilon(), 1e-13 * out.at_v.grad.norm()};
  const bool ascending = near < far;
  const double w = ascending ? bracketed_root(derivative, near, far, near_value, far_value, stop)
                             : bracketed_root(derivative, far, near, far_value, near_value, stop);
  derivative(w);
  out.v = v0 + w * z;
  out.at_v = std::move(last);
  return out;
}

NewtonResult minimize_phi(const PhiEvaluator& phi, const VectorXd& b, VectorXd v) {
  const Eigen::Index k = b.size();
  v /= v.dot(b);
  NewtonResult out;
  out.at_v = phi(v);
  if (k == 1) {
    out.v = v;
    return out;
  }
  const Eigen::HouseholderQR<MatrixXd> qr(b);
  const MatrixXd q = qr.householderQ() * MatrixXd::Identity(k, k);
  const MatrixXd z = q.rightCols(k - 1);
  if (k == 2) {
    out.v = v;
    return minimize_phi_on_line(phi, z.col(0), std::move(out));
  }
  constexpr int max_iterations = 100;
  for (; out.iterations < max_iterations; ++out.iterations) {
    const PhiEvaluation& now = out.at_v;
    const VectorXd gr = z.transpose() * now.grad;
    // Converged: the gradient is normal to the plane to within round-off of phi's sums.
    if (gr.norm() <= 1e-13 * now.grad.norm()) break;
    const MatrixXd hr = z.transpose() * now.hessian * z;
    VectorXd dr;
    const Eigen::LLT<MatrixXd> llt(hr + 1e-14 * hr.trace() * MatrixXd::Identity(k - 1, k - 1));
    if (hr.trace() > 0.0 && llt.info() == Eigen::Success) dr = -llt.solve(gr);
    if (dr.size() == 0 || !dr.allFinite() || gr.dot(dr) >= 0.0) dr = -gr * (0.25 * v.norm() / gr.norm());
    const double slope = gr.dot(dr);
    double alpha = 1.0;
    bool accepted = false;
    for (int halving = 0; halving < 60; ++halving, alpha *= 0.5) {
      const VectorXd trial = v + alpha * (z * dr);
      PhiEvaluation at_trial = phi(trial);
      // Near the minimum phi changes by less than its round-off, which is that of its parts
      // (integrals of rows of unit rms weighted by v), not of phi: where the parts nearly cancel,
      // phi is small and its last digits are noise. There a step that shrinks the reduced
      // gradient without raising phi beyond that round-off is progress.
      const bool descends = at_trial.phi <= now.phi + 1e-4 * alpha * slope && at_trial.phi < now.phi;
      const double round_off = 1e-13 * (now.phi + v.lpNorm<1>());
      const bool flat_but_closer = at_trial.phi <= now.phi + round_off &&
                                   (z.transpose() * at_trial.grad).norm() < 0.5 * gr.norm();
      if (descends || flat_but_closer) {
        v = trial;
        out.at_v = std::move(at_trial);
        accepted = true;
        break;
      }
    }
    // No descent left within round-off: v is the minimum to machine precision.
    if (!accepted) break;
  }
  out.v = v;
  return out;
}

// ---------------------------------------------------------------------------------------------
// One orbit, one held set: everything that does not depend on the sun

class ProfileSolver {
 public:
  ProfileSolver(const Orbit& orbit, const Environment& env, const HeldSet& held, ChargeFamily family,
                ShadowModel shadow)
      : orbit_(orbit), env_(env), held_(held), family_(family), shadow_(shadow) {
    validate(env);
    validate(orbit, env);
    if (const auto why = charge_family_refusal(held, family, problem_file_charge_words))
      throw InputError("hold", held.to_string(), *why);
    const SingularPlaces places = singular_places(orbit);
    if (places.equatorial) {
      structural_.emplace(ProfileStatus::equatorial_orbit,
                     "the orbit is equatorial (i = 0 or 180 deg): the node h is undefined and SRP's rates of h "
                     "and g are unbounded");
      return;
    }
    if (places.circular) {
      structural_.emplace(ProfileStatus::circular_orbit,
                     "the orbit is circular (e = 0): the argument of perigee g and the mean anomaly, counted "
                     "from perigee, are undefined");
      return;
    }
    series_ = rate_series(orbit, env);
    rows_.elements = held.elements();
    const auto k = static_cast<Eigen::Index>(rows_.elements.size());
    rows_.scale.resize(k);
    rows_.mean_abs.resize(k);
    const auto n = static_cast<std::size_t>(series_.samples);
    MatrixXd samples(k, static_cast<Eigen::Index>(n));
    for (Eigen::Index r = 0; r < k; ++r) {
      const std::vector<double>& y = series_.values[index(rows_.elements[static_cast<std::size_t>(r)])];
      double sum2 = 0.0;
      for (const double value : y) sum2 += value * value;
      rows_.scale[r] = std::sqrt(sum2 / static_cast<double>(n));
      for (std::size_t j = 0; j < n; ++j)
        samples(r, static_cast<Eigen::Index>(j)) = rows_.scale[r] > 0.0 ? y[j] / rows_.scale[r] : 0.0;
      rows_.mean_abs[r] = samples.row(r).cwiseAbs().mean();
    }
    if (family == ChargeFamily::constant) {
      const Element x = rows_.elements.front();
      const double authority_scale =
          env.dipole_T_m3 / (orbit.a_m * orbit.a_m * orbit.a_m) * (x == Element::a ? orbit.a_m : 1.0);
      if (!(std::abs(series_.cos_coeff[index(x)][0]) > no_authority_threshold * authority_scale))
        structural_.emplace(ProfileStatus::no_authority,
                       "the Lorentz rate of " + std::string(held_symbol(x)) +
                           " per unit charge averages to zero over this orbit: no constant charge can hold it");
      return;
    }
    // Rates that are linearly dependent over the orbit leave some b unreachable by any history.
    gram_ = samples * samples.transpose() / static_cast<double>(n);
    const Eigen::SelfAdjointEigenSolver<MatrixXd> eigen(gram_, Eigen::EigenvaluesOnly);
    series_cut_ = eigen.eigenvalues().minCoeff() > cut_series_conditioning * eigen.eigenvalues().maxCoeff()
                      ? series_cut
                      : series_cut_near_dependent;
    keep_harmonics_above(series_, series_cut_, orbit.a_m);
    rows_.grid_samples = static_cast<std::size_t>(std::max(sign_grid_min_samples, series_.samples));
    for (const Element x : rows_.elements) {
      GridValues grid = grid_from_series(series_, x, rows_.grid_samples);
      rows_.grid_values[index(x)] = std::move(grid.values);
      rows_.grid_slopes[index(x)] = std::move(grid.slopes);
    }
    if (!(eigen.eigenvalues().minCoeff() > 1e-10 * eigen.eigenvalues().maxCoeff())) {
      if (held.contains(Element::a) && held.contains(Element::e) && held.contains(Element::i))
        structural_.emplace(ProfileStatus::energy_momentum,
                       "a, e and i cannot be held together: the co-rotating field conserves E - omega_E L_z for "
                       "any charge history (F . v = omega_E z . (r x F)), so c_a adot + c_e edot + c_i idot = 0 "
                       "for the Lorentz rates while SRP's rates do not obey it");
      else
        structural_.emplace(ProfileStatus::dependent_rates,
                       "the Lorentz rates per unit charge of " + held.to_string() +
                           " are linearly dependent over this orbit: no charge history sets them independently");
    }
  }

  // A profile with the dual direction it was solved with, v* on the plane v . b_unit = 1 (empty
  // unless switched), and phi there: a warm start for a nearby th, and the gradient's base point.
  struct Solved {
    ChargeProfile profile;
    VectorXd dual;
    std::optional<PhiEvaluation> at_dual;
  };

  // The profile at th; warm (optional) a dual direction of a nearby th.
  Solved solve(double sun_longitude_rad, const VectorXd& warm) const {
    if (!std::isfinite(sun_longitude_rad)) throw InputError("sun longitude th (rad)", sun_longitude_rad, "a finite angle");
    Solved solved_profile;
    ChargeProfile& out = solved_profile.profile;
    out.family = family_;
    out.held = held_;
    out.sun_longitude_rad = sun_longitude_rad;
    out.shadow = shadow_;
    if (structural_) {
      out.status = structural_->first;
      out.reason = structural_->second;
      return solved_profile;
    }
    out.srp_rates = secular_srp_element_rates(orbit_, env_, sun_longitude_rad, shadow_).rates;
    out.certificate.samples_per_orbit = series_.samples;
    const auto k = static_cast<Eigen::Index>(rows_.elements.size());
    const VectorXd b = held_b(out.srp_rates);

    std::array<double, element_count> lorentz{};
    if (family_ == ChargeFamily::constant) {
      const Element x = rows_.elements.front();
      const double q = -out.srp_rates[x] / series_.cos_coeff[index(x)][0];
      out.peak_C_kg = std::abs(q);
      out.sign_at_perigee = q >= 0.0 ? 1.0 : -1.0;
      out.fraction_positive = q > 0.0 ? 1.0 : 0.0;
      for (const Element y : all_elements) lorentz[index(y)] = q * series_.cos_coeff[index(y)][0];
    } else if (b.norm() > 0.0) {
      const PhiEvaluator phi(series_, rows_);
      // On the plane v . b_unit = 1 the dual direction is of order one whatever the size of b, so
      // that round-off in v stays below the resolution the certificate asks for.
      const double b_norm = b.norm();
      // Starts, in order: the warm start (a nearby th's dual or the window search's, turned to
      // face b), the dual of the least-squares history (q = w . y', G w = b), whose signs are those
      // of the least-peak history for well-conditioned sets, then b itself and each held axis. The first solve that meets the
      // certificate is taken; phi is convex, so another start only helps where the safeguarded
      // Newton stalled on a sign pattern.
      std::vector<VectorXd> starts;
      if (warm.size() == k && warm.allFinite() && warm.dot(b) != 0.0) starts.push_back(warm.dot(b) > 0.0 ? warm : -warm);
      starts.push_back(gram_.ldlt().solve(b));
      starts.push_back(b);
      for (Eigen::Index r = 0; r < k; ++r)
        if (b[r] != 0.0) starts.push_back(VectorXd::Unit(k, r) * (b[r] > 0.0 ? 1.0 : -1.0));
      NewtonResult solved;
      double residual = 0.0, t_dual = 0.0, t_primal = 0.0;
      for (const VectorXd& start : starts) {
        if (!(start.dot(b) > 0.0)) continue;
        solved = minimize_phi(phi, b / b_norm, start);
        const PhiEvaluation& at = solved.at_v;
        t_dual = solved.v.dot(b) / at.phi;  // = b_norm / phi on the plane
        t_primal = at.grad.dot(b) / at.grad.squaredNorm();
        residual = 0.0;
        for (Eigen::Index r = 0; r < k; ++r)
          residual = std::max(residual, std::abs(t_dual * at.grad[r] - b[r]) /
                                            std::max(std::abs(b[r]), t_dual * rows_.mean_abs[r]));
        if (residual <= max_equation_residual && std::abs(t_primal - t_dual) / t_dual <= max_duality_gap) break;
      }
      solved_profile.dual = solved.v;
      solved_profile.at_dual = solved.at_v;
      const PhiEvaluation& at = solved.at_v;
      out.certificate = {residual, std::abs(t_primal - t_dual) / t_dual, solved.iterations, series_.samples};
      // Seen where the held rates are nearly dependent (e and i held on a face g = 0, 90, 180 deg:
      // phi ~ 0 and a gap of 1e31) and, marginally, with a shadow: a status that names the orbit,
      // never a number that is not proved.
      if (!(residual <= max_equation_residual && out.certificate.duality_gap <= refused_duality_gap)) {
        out.status = ProfileStatus::uncertified;
        out.reason = "the least-peak history of " + held_.to_string() + " failed its certificate at a = " +
                     format_number(orbit_.a_m) + " m, e = " + format_number(orbit_.e) + ", i = " +
                     format_number(orbit_.i_rad) + " rad, h = " + format_number(orbit_.h_rad) + " rad, g = " +
                     format_number(orbit_.g_rad) + " rad, th = " + format_number(sun_longitude_rad) +
                     " rad (equation residual " + format_number(residual) + ", duality gap " +
                     format_number(out.certificate.duality_gap) + "): the held rates are nearly dependent here";
        return solved_profile;
      }
      out.peak_C_kg = t_dual;
      out.sign_at_perigee = at.sign_at_perigee;
      out.fraction_positive = fraction_positive(at, orbit_.e);
      for (const double ez : at.zeros_E) {
        const double m = ez - orbit_.e * std::sin(ez);
        out.switch_mean_anomalies_rad.push_back(m >= units::two_pi ? m - units::two_pi : m);
      }
      std::sort(out.switch_mean_anomalies_rad.begin(), out.switch_mean_anomalies_rad.end());
      const std::array<double, element_count> mean = signed_mean(series_, all_elements, at);
      for (const Element y : all_elements) lorentz[index(y)] = t_dual * mean[index(y)];
    }
    out.lorentz_rates = {lorentz[0], lorentz[1], lorentz[2], lorentz[3], lorentz[4]};
    out.residual_rates = {out.srp_rates.a_m_s + lorentz[0], out.srp_rates.e_per_s + lorentz[1],
                          out.srp_rates.i_rad_s + lorentz[2], out.srp_rates.h_rad_s + lorentz[3],
                          out.srp_rates.g_rad_s + lorentz[4]};
    return solved_profile;
  }

  // dt*/dx by the envelope theorem at the dual optimum v* (normalized on the plane v . b = 1 of
  // unit b): t* = (v* . b) / phi(v*), and at the optimum the motion of v* does not count, so
  //   dt*/dx = (v* . db/dx - t* dphi/dx |_(v* fixed)) / phi(v*).
  // db/dx by central differences of b; dphi/dx = <sign(v*.Gamma) v* . dGamma/dx>, the zeros'
  // motion contributing nothing because |v*.Gamma| vanishes there, as the difference of the two
  // perturbed series' averages against the signs of v*.Gamma at x. Not as a difference of phi
  // itself: where v*.Gamma nearly touches zero (a pair of close switches, common near circular
  // orbits), a step of 1e-6 in e opens the pair on one side and closes it on the other, and phi's
  // difference then carries the area of the dip: at e = 0.001 that turned dt*/de from
  // +4.4e-4 to -1.5e-2 C/kg per unit e, and stalled the optimizer.
  // The gradients of one orbit share its perturbed rate series, the costly part, made at the
  // first one asked for: eight of them, for a, e, i and g. The co-rotating dipole is symmetric
  // about the Earth's axis, so the rates per unit charge do not depend on the node h: dphi/dh = 0
  // and h enters through b alone.
  std::optional<std::array<double, element_count>> gradient(const Solved& at) const {
    if (family_ != ChargeFamily::switched || at.profile.status != ProfileStatus::ok || !at.at_dual) return std::nullopt;
    const auto k = static_cast<Eigen::Index>(rows_.elements.size());
    const double th = at.profile.sun_longitude_rad;
    const auto b_of = [&](const Orbit& o) { return held_b(secular_srp_element_rates(o, env_, th, shadow_).rates); };
    const VectorXd& v = at.dual;
    const PhiEvaluation& at_v = *at.at_dual;
    const double phi = at_v.phi;
    const double t = v.dot(b_of(orbit_)) / phi;
    // v* . <sign(v*.Gamma) Gamma'> of a perturbed series, against the signs at x.
    const auto phi_with_signs_at_x = [&](const RateSeries& series) {
      const std::array<double, element_count> mean = signed_mean(series, rows_.elements, at_v);
      double value = 0.0;
      for (Eigen::Index r = 0; r < k; ++r)
        value += v[r] * mean[index(rows_.elements[static_cast<std::size_t>(r)])] / rows_.scale[r];
      return value;
    };
    std::array<double, element_count> out{};
    for (const Element x : all_elements) {
      const double step = x == Element::a ? 1e-6 * orbit_.a_m : 1e-6;
      Orbit plus = orbit_, minus = orbit_;
      plus.*orbit_member(x) += step;
      minus.*orbit_member(x) -= step;
      const double db = v.dot(b_of(plus) - b_of(minus)) / (2.0 * step);
      double dphi = 0.0;
      if (x != Element::h) {
        std::optional<std::pair<RateSeries, RateSeries>>& series = perturbed_series_[index(x)];
        if (!series) {
          series.emplace(rate_series(plus, env_), rate_series(minus, env_));
          keep_harmonics_above(series->first, series_cut_, plus.a_m);
          keep_harmonics_above(series->second, series_cut_, minus.a_m);
        }
        dphi = (phi_with_signs_at_x(series->first) - phi_with_signs_at_x(series->second)) / (2.0 * step);
      }
      out[index(x)] = (db - t * dphi) / phi;
    }
    return out;
  }

  // For two held elements without a shadow, b(th) = C cos th + S sin th, so t*(th) = max over v
  // of v . b(th) / phi(v), and max over th of t*(th) = max over v of N(v) / phi(v), N(v) =
  // sqrt((v . C)^2 + (v . S)^2) the amplitude of v . b(th) over a year: v only turns on a half
  // circle, a 1-D search with one phi per point and no Newton solve inside. Its local maxima, the
  // crests, are the interior local maxima of t*(th) too: at an interior maximum th0 of t* with
  // dual v0, v0 . b(th) / phi(v0) <= t*(th) <= t*(th0) near th0, so th0 is v0's crest in th, and
  // no v near v0 does better over th. The peak over a window is thus t* at its ends or at a crest
  // inside it, each a solve.
  bool has_direct_window_search() const {
    return !structural_ && shadow_ == ShadowModel::none && family_ == ChargeFamily::switched &&
           rows_.elements.size() == 2;
  }
  struct Crest {
    VectorXd dual;             // v, of unit length: the dual optimum at sun_longitude_rad up to sign
    double sun_longitude_rad;  // where v . b(th) peaks, in (-pi, pi]; t* has period pi
    double ratio;              // N(v) / phi(v): t* there
  };
  // dt*/dth at a solved profile: by Danskin's theorem the derivative of v . b(th) / phi(v) at the
  // maximizing v, and without a shadow b(th)' = b(th + pi/2).
  double sun_slope(const Solved& at) const {
    if (!at.at_dual || at.dual.size() == 0) return 0.0;  // b = 0 there: t* = 0 at every th
    const double turned = at.profile.sun_longitude_rad + 0.5 * units::pi;
    return at.dual.dot(held_b(secular_srp_element_rates(orbit_, env_, turned, shadow_).rates)) / at.at_dual->phi;
  }

  // Every crest, found once per orbit and kept for all its windows.
  const std::vector<Crest>& crests() const {
    if (crests_) return *crests_;
    const PhiEvaluator phi(series_, rows_);
    const Eigen::Vector2d b_cos = held_b(secular_srp_element_rates(orbit_, env_, 0.0, shadow_).rates);
    const Eigen::Vector2d b_sin = held_b(secular_srp_element_rates(orbit_, env_, 0.5 * units::pi, shadow_).rates);
    // The first two derivatives of log(N / phi) in psi, v = (cos psi, sin psi): N^2 = v^T S v
    // with S = C C^T + S S^T, and phi' = grad . w, phi'' = w^T H w - phi, w = dv/dpsi.
    const Eigen::Matrix2d sun_gram = b_cos * b_cos.transpose() + b_sin * b_sin.transpose();
    struct RatioAt {
      Crest crest;
      ValueAndSlope log_slope;
    };
    const auto ratio_at = [&](double psi) {
      const Eigen::Vector2d v(std::cos(psi), std::sin(psi)), w(-std::sin(psi), std::cos(psi));
      const PhiEvaluation at = phi(v);
      const double f = v.dot(sun_gram * v), f1 = 2.0 * w.dot(sun_gram * v), f2 = 2.0 * (w.dot(sun_gram * w) - f);
      const double phi1 = at.grad.dot(w) / at.phi, phi2 = w.dot(at.hessian * w) / at.phi - 1.0;
      const SunLinear<double> x{v.dot(b_cos), v.dot(b_sin)};
      return RatioAt{{v, std::atan2(x.sin_coeff, x.cos_coeff), std::sqrt(f) / at.phi},
                     {0.5 * f1 / f - phi1, 0.5 * f2 / f - 0.5 * (f1 / f) * (f1 / f) - (phi2 - phi1 * phi1)}};
    };
    // The ratio has period pi in psi (v and -v give the same N and phi), and can have several local
    // maxima: each sign change of its log-derivative D from + to - on the grid is refined by
    // Newton's method. A crest and a trough between two points leave D's sign the same at both;
    // D's slopes there show it (the cubic through D and D' at the ends dips through zero,
    // may_dip_through_zero), and D at the cubic's extremum splits the cell: on 600 random orbits
    // (seeded, half of them near-circular LEO) the screen looked 14 times and found 3 crests the
    // sign changes alone missed. Where a kink of t* lies between two crests in one cell
    // (the sign pattern of v . Gamma changing), one of them can still be missed: window_peak
    // checks for that in a window shorter than half a year (t* rising into it from its reported
    // end); over half a year or more nothing does, and the grid's 16 points are the guard (they
    // found every year's peak of the 600 orbits against 360 solves each). Eight points, even with
    // the screen, missed the highest crest of one of the 600 by 1.4%.
    constexpr std::size_t grid = 16;
    const double step = units::pi / grid;
    std::vector<RatioAt> at_grid;
    for (std::size_t j = 0; j < grid; ++j) at_grid.push_back(ratio_at(step * static_cast<double>(j)));
    std::vector<Crest> found;
    const auto refine = [&](double lo, double hi, double at_lo, double at_hi) {
      found.push_back(
          ratio_at(bracketed_root([&](double x) { return ratio_at(x).log_slope; }, lo, hi, at_lo, at_hi)).crest);
    };
    for (std::size_t j = 0; j < grid; ++j) {
      const ValueAndSlope& lo = at_grid[j].log_slope;
      const ValueAndSlope& hi = at_grid[j + 1 == grid ? 0 : j + 1].log_slope;
      const double psi = step * static_cast<double>(j);
      if (lo.value > 0.0 && hi.value <= 0.0) {
        refine(psi, psi + step, lo.value, hi.value);
        continue;
      }
      // Same sign at both ends: a dip of D through zero (from +) or a bump (from -) inside. (A
      // change from - to + is a trough.)
      if ((lo.value > 0.0) != (hi.value > 0.0)) continue;
      const double sign = lo.value > 0.0 ? 1.0 : -1.0;
      if (!(sign * lo.slope < 0.0 && sign * hi.slope > 0.0 &&
            may_dip_through_zero(sign * lo.value, sign * lo.slope * step, sign * hi.value, sign * hi.slope * step)))
        continue;
      const double probe = psi + step * hermite_extremum(lo.value, lo.slope * step, hi.value, hi.slope * step);
      const double at_probe = ratio_at(probe).log_slope.value;
      if (sign > 0.0 && at_probe <= 0.0) refine(psi, probe, lo.value, at_probe);
      if (sign < 0.0 && at_probe > 0.0) refine(probe, psi + step, at_probe, hi.value);
    }
    // No sign change on the grid (a ratio flat to round-off): the grid's best point.
    if (found.empty())
      found.push_back(std::max_element(at_grid.begin(), at_grid.end(), [](const RatioAt& l, const RatioAt& r) {
                        return l.crest.ratio < r.crest.ratio;
                      })->crest);
    crests_ = std::move(found);
    return *crests_;
  }

 private:
  // b of the held rows, normalized as phi's rows are: -(SRP's rate of x) / scale_x.
  VectorXd held_b(const ElementRates& srp) const {
    VectorXd b(static_cast<Eigen::Index>(rows_.elements.size()));
    for (Eigen::Index r = 0; r < b.size(); ++r) b[r] = -srp[rows_.elements[static_cast<std::size_t>(r)]] / rows_.scale[r];
    return b;
  }

  Orbit orbit_;
  Environment env_;
  HeldSet held_;
  ChargeFamily family_;
  ShadowModel shadow_;
  std::optional<std::pair<ProfileStatus, std::string>> structural_;
  RateSeries series_;
  double series_cut_ = series_cut_near_dependent;  // keep_harmonics_above's, for series_ and its neighbours
  // The series of the orbit stepped up and down in each element, made by the first gradient.
  mutable std::array<std::optional<std::pair<RateSeries, RateSeries>>, element_count> perturbed_series_;
  mutable std::optional<std::vector<Crest>> crests_;
  HeldRows rows_;
  MatrixXd gram_;
};

}  // namespace

ChargeProfile solve_charge_profile(const Orbit& orbit, const Environment& env, const HeldSet& held,
                                   ChargeFamily family, double sun_longitude_rad, ShadowModel shadow) {
  return ProfileSolver(orbit, env, held, family, shadow).solve(sun_longitude_rad, VectorXd()).profile;
}

std::optional<std::array<double, element_count>> least_peak_gradient(const Orbit& orbit, const Environment& env,
                                                                     const HeldSet& held, double sun_longitude_rad,
                                                                     ShadowModel shadow) {
  const ProfileSolver solver(orbit, env, held, ChargeFamily::switched, shadow);
  return solver.gradient(solver.solve(sun_longitude_rad, VectorXd()));
}

namespace {

using Solved = ProfileSolver::Solved;

// The largest t* Brent's method finds in [lo, hi], each point a solve warm-started from the one
// before (warm: a nearby th's dual to begin with); the best solve it made, or the first unproved
// one, which could hide the peak.
Solved brent_peak(const ProfileSolver& solver, double lo, double hi, VectorXd warm) {
  std::optional<Solved> best, unproved;
  const auto negative_peak = [&](double th) {
    Solved at = solver.solve(th, warm);
    if (at.dual.size() > 0) warm = at.dual;
    const double peak = at.profile.peak_C_kg;
    if (at.profile.status != ProfileStatus::ok) {
      if (!unproved) unproved = std::move(at);
    } else if (!best || peak > best->profile.peak_C_kg) {
      best = std::move(at);
    }
    return -peak;
  };
  std::uintmax_t iterations = 100;
  boost::math::tools::brent_find_minima(negative_peak, lo, hi, 40, iterations);
  return unproved ? *unproved : *best;
}

// The peak over one window. `solved_ends`: the solves at window ends so far, which the parts of
// one window share.
Solved window_peak(const ProfileSolver& solver, const SunWindow& window, ShadowModel shadow,
                   std::vector<Solved>& solved_ends) {
  VectorXd warm;
  const auto solve = [&](double th) {
    Solved out = solver.solve(th, warm);
    if (out.dual.size() > 0) warm = out.dual;
    return out;
  };
  if (window.hi_rad > window.lo_rad && solver.has_direct_window_search()) {
    const std::vector<ProfileSolver::Crest>& crests = solver.crests();
    // The first of th_c + k pi at or above th (the window may lie anywhere on the real line:
    // validate(SunWindow) takes any finite one up to 360 deg long).
    const auto first_at_or_above = [](double crest_rad, double th) {
      return crest_rad + units::pi * std::ceil((th - crest_rad) / units::pi);
    };
    if (window.hi_rad - window.lo_rad >= units::pi) {  // holds every th modulo pi: the best crest
      const ProfileSolver::Crest& best = *std::max_element(
          crests.begin(), crests.end(), [](const auto& l, const auto& r) { return l.ratio < r.ratio; });
      warm = best.dual;
      return solve(std::max(window.lo_rad, first_at_or_above(best.sun_longitude_rad, window.lo_rad)));
    }
    std::optional<Solved> best;
    // false where a solve is not ok: an unproved point could hide the peak, so it is the result.
    const auto consider = [&](Solved candidate) {
      const bool ok = candidate.profile.status == ProfileStatus::ok;
      if (!ok || !best || candidate.profile.peak_C_kg > best->profile.peak_C_kg) best = std::move(candidate);
      return ok;
    };
    for (const double end : {window.lo_rad, window.hi_rad}) {
      const auto known = std::find_if(solved_ends.begin(), solved_ends.end(),
                                      [&](const Solved& e) { return e.profile.sun_longitude_rad == end; });
      if (known != solved_ends.end() && known->dual.size() > 0) warm = known->dual;
      if (!consider(known != solved_ends.end() ? *known : solved_ends.emplace_back(solve(end)))) return *best;
    }
    for (const ProfileSolver::Crest& crest : crests)
      for (double th = first_at_or_above(crest.sun_longitude_rad, window.lo_rad); th < window.hi_rad; th += units::pi) {
        if (th <= window.lo_rad) continue;  // the end's own solve (or an ulp below it, by round-off)
        warm = crest.dual;
        if (!consider(solve(th))) return *best;
      }
    // An end that beats every crest inside, yet where t* rises into the window, means a crest the
    // search missed (WindowPeakAtACrestTheDualSearchMisses has one): Brent's method on t*(th) over
    // the window then finds a higher point, a local maximum.
    const double th_best = best->profile.sun_longitude_rad;
    const bool rises_inward = (th_best == window.lo_rad && solver.sun_slope(*best) > 0.0) ||
                              (th_best == window.hi_rad && solver.sun_slope(*best) < 0.0);
    if (rises_inward) consider(brent_peak(solver, window.lo_rad, window.hi_rad, best->dual));
    return *best;
  }
  Solved best = solve(window.lo_rad);
  if (best.profile.status != ProfileStatus::ok || window.hi_rad == window.lo_rad) return best;
  // Without a shadow b(th + pi) = -b(th), so t* has period pi.
  const double hi = shadow == ShadowModel::none ? std::min(window.hi_rad, window.lo_rad + units::pi) : window.hi_rad;
  const double span = hi - window.lo_rad;
  const int intervals = std::max(2, static_cast<int>(std::ceil(span / (units::pi / 32.0))));
  std::vector<double> theta(static_cast<std::size_t>(intervals) + 1), peak(theta.size());
  for (std::size_t j = 0; j < theta.size(); ++j) {
    theta[j] = window.lo_rad + span * static_cast<double>(j) / intervals;
    Solved p = j == 0 ? best : solve(theta[j]);
    if (p.profile.status != ProfileStatus::ok) return p;  // an unproved point could hide the peak
    peak[j] = p.profile.peak_C_kg;
    if (p.profile.peak_C_kg > best.profile.peak_C_kg) best = std::move(p);
  }
  for (std::size_t j = 0; j < theta.size(); ++j) {
    const bool left_ok = j == 0 || peak[j] >= peak[j - 1];
    const bool right_ok = j + 1 == theta.size() || peak[j] >= peak[j + 1];
    if (!(left_ok && right_ok)) continue;
    const double lo = theta[j == 0 ? 0 : j - 1], hi_j = theta[std::min(j + 1, theta.size() - 1)];
    Solved p = brent_peak(solver, lo, hi_j, warm);
    if (p.profile.status != ProfileStatus::ok) return p;
    if (p.profile.peak_C_kg > best.profile.peak_C_kg) best = std::move(p);
  }
  return best;
}

std::vector<Solved> window_peaks(const ProfileSolver& solver, std::span<const SunWindow> windows, ShadowModel shadow) {
  std::vector<Solved> out, solved_ends;
  out.reserve(windows.size());
  for (const SunWindow& window : windows) out.push_back(window_peak(solver, window, shadow, solved_ends));
  return out;
}

}  // namespace

ChargeProfile peak_charge_profile(const Orbit& orbit, const Environment& env, const HeldSet& held, ChargeFamily family,
                                  const SunWindow& window, ShadowModel shadow) {
  return peak_charge_profiles(orbit, env, held, family, std::span<const SunWindow>(&window, 1), shadow).front();
}

std::vector<ChargeProfile> peak_charge_profiles(const Orbit& orbit, const Environment& env, const HeldSet& held,
                                                ChargeFamily family, std::span<const SunWindow> windows,
                                                ShadowModel shadow) {
  for (const SunWindow& window : windows) validate(window);
  std::vector<ChargeProfile> out;
  for (Solved& peak : window_peaks(ProfileSolver(orbit, env, held, family, shadow), windows, shadow))
    out.push_back(std::move(peak.profile));
  return out;
}

std::vector<ProfilePeakWithGradient> peak_charge_profiles_with_gradients(const Orbit& orbit, const Environment& env,
                                                                         const HeldSet& held,
                                                                         std::span<const SunWindow> windows,
                                                                         ShadowModel shadow) {
  for (const SunWindow& window : windows) validate(window);
  const ProfileSolver solver(orbit, env, held, ChargeFamily::switched, shadow);
  std::vector<Solved> peaks = window_peaks(solver, windows, shadow);
  const bool all_ok =
      std::all_of(peaks.begin(), peaks.end(), [](const Solved& p) { return p.profile.status == ProfileStatus::ok; });
  std::vector<ProfilePeakWithGradient> out;
  for (Solved& peak : peaks) {
    std::optional<std::array<double, element_count>> gradient;
    if (all_ok) gradient = solver.gradient(peak);
    out.push_back({std::move(peak.profile), gradient});
  }
  return out;
}

}  // namespace qbal
