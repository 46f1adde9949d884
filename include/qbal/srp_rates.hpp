#pragma once
// The one function that gives the time-averaged (secular) SRP drift of all five elements at one
// sun longitude, with or without the Earth's shadow. The balancing laws, the charge profiles
// (charge_profile.hpp: b = -<xdot_SRP> for each held element) and the shadow-aware peaks all take
// their SRP rates from here, so that a change of SRP model is made in one place.
#include "qbal/elements.hpp"
#include "qbal/environment.hpp"
#include "qbal/orbit.hpp"
#include "qbal/shadow.hpp"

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

// The share of the time averages accumulated on the arc of eccentric anomaly [begin, end] in full
// sunlight, in closed form: (1 / 2 pi) times the integral of the Gauss rates over the arc's mean
// anomaly. Over [0, 2 pi] it is the sunlit law; the shadow models subtract it over umbra arcs.
ElementRates srp_arc_rates(const Orbit& orbit, const Environment& env, double sun_longitude_rad, double begin_E_rad,
                           double end_E_rad);

}  // namespace qbal
