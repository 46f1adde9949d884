#pragma once
// The one function that gives the time-averaged (secular) SRP drift of all five elements at one
// sun longitude, with or without the Earth's shadow. The balancing laws, the charge profiles
// (charge_profile.hpp: b = -<xdot_SRP> for each held element) and the shadow-aware peaks all take
// their SRP rates from here, so that a change of SRP model is made in one place.
#include "qbal/eclipse.hpp"
#include "qbal/elements.hpp"
#include "qbal/environment.hpp"
#include "qbal/orbit.hpp"
#include "qbal/shadow.hpp"
#include "qbal/srp_laws.hpp"

namespace qbal {

struct SrpElementRatesResult {
  ElementRates rates;            // <dx/dt> from SRP (m/s for a, 1/s for e, rad/s for i, h, g)
  double shadow_fraction = 0.0;  // fraction of the period with SRP off (time-weighted; 0 for `none`)
};

// Singular places, as for the balance (balance.hpp): at e = 0 the g rate is unbounded (1/e);
// at sin i = 0 the h rate (and through cos i the g rate) is unbounded. The result is then not
// finite; callers classify with singular_places(orbit) before reading those rates. Does not
// validate the orbit or the environment.
//
// none: the sunlit closed forms (h and g: srp_laws.hpp). cylindrical, conical: the sunlit law minus
// the shadow's share: the arcs of eclipse.hpp's locate_eclipse, in closed form in eccentric anomaly
// over each umbra arc, by Gauss-Legendre weighted by the occulted part of the sun's disk over each
// penumbra arc.
SrpElementRatesResult secular_srp_element_rates(const Orbit& orbit, const Environment& env, double sun_longitude_rad,
                                                ShadowModel shadow);

// The same rates for one orbit at many sun longitudes (a peak over a year evaluates hundreds): what
// depends on the orbit alone is computed once. secular_srp_element_rates is OrbitSrpRates(...).at(th).
class OrbitSrpRates {
 public:
  OrbitSrpRates(const Orbit& orbit, const Environment& env, ShadowModel shadow);

  SrpElementRatesResult at(double sun_longitude_rad) const;

  // The rates and the eclipse geometry they were made from, for callers that need both (the arcs
  // tell where the rates have a cusp in th) at the cost of one eclipse location.
  struct WithEclipse {
    SrpElementRatesResult result;
    EclipseGeometry eclipse;
  };
  WithEclipse with_eclipse(double sun_longitude_rad) const;

  // The geometry alone (locate_eclipse for this orbit and the sun at th).
  EclipseGeometry eclipse(double sun_longitude_rad) const;

  // The rates with SRP on all around the orbit: at(th) wherever eclipse(th) has no shadowed arc,
  // without the cost of locating one.
  ElementRates sunlit(double sun_longitude_rad) const;

 private:
  Orbit orbit_;
  Environment env_;
  ShadowModel shadow_;
  OrbitAngles<double> angles_;
  PerifocalFrame<double> frame_;
  double eta_, mean_motion_rad_s_;
  SrpRates<double> sunlit_hg_;
};

// The share of the time averages accumulated on the arc of eccentric anomaly [begin, end] in full
// sunlight, in closed form: (1 / 2 pi) times the integral of the Gauss rates over the arc's mean
// anomaly. Over [0, 2 pi] it is the sunlit law; the shadow models subtract it over umbra arcs.
ElementRates srp_arc_rates(const Orbit& orbit, const Environment& env, double sun_longitude_rad, double begin_E_rad,
                           double end_E_rad);

}  // namespace qbal
