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
SrpElementRatesResult secular_srp_element_rates(const Orbit& orbit, const Environment& env, double sun_longitude_rad,
                                                ShadowModel shadow);

}  // namespace qbal
