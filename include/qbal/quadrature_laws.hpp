#pragma once
// The referee law set: averages of the Gauss equations evaluated with the actual force vectors
// (forces.hpp), by the trapezoidal rule. The integrands are smooth and periodic, so the rule
// converges geometrically, with rate acosh(1/e) per node; the node count is chosen from e so
// that the truncation error is far below 1e-12 relative.
#include "qbal/averaged_rates.hpp"
#include "qbal/orbit.hpp"
#include "qbal/shadow.hpp"
#include "qbal/srp_rates.hpp"

namespace qbal {

enum class AnomalyAverage {
  mean,  // uniform in mean anomaly: the secular (time) average, the default
  true_anomaly,  // uniform in true anomaly: what the paper's closed forms are
};

struct QuadratureOptions {
  AnomalyAverage over = AnomalyAverage::mean;
  int nodes = 0;  // 0: chosen from e; otherwise at least 8
};

// Number of trapezoidal nodes used for eccentricity e when QuadratureOptions::nodes is 0.
int default_quadrature_nodes(double e);

// Singular places: at e = 0 the g rates are NaN (the argument of perigee is undefined and the
// Gauss equation for g has 1/e); at i = 0 or 180 deg the h and g rates (SRP and Lorentz, through
// the 1/sin i of the Gauss equations) are infinite or NaN.
// evaluation.hpp classifies both before it reads the rates. Throws InputError for nodes in 1..7.
AveragedRates quadrature_rates(const Orbit& o, const Environment& env, const QuadratureOptions& options = {});

}  // namespace qbal

namespace qbal {

// The referee of secular_srp_element_rates (srp_rates.hpp): the SRP rates of all five elements at
// sun longitude th, averaged over mean anomaly by composite Gauss-Legendre in eccentric anomaly of
// gauss_rates driven by sunlit_fraction(r) srp_accel(th) (forces.hpp, eclipse.hpp), arc by arc
// between the shadow boundaries that locate_eclipse finds (never a masked uniform grid: the
// integrand jumps at a boundary). It knows none of the closed forms; it shares the locator.
// Singular places as for quadrature_rates (g at e = 0, h and g at sin i = 0).
SrpElementRatesResult quadrature_srp_element_rates(const Orbit& o, const Environment& env, double sun_longitude_rad,
                                                   ShadowModel shadow);

}  // namespace qbal
