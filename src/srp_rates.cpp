#include "qbal/srp_rates.hpp"

#include <cmath>

#include "qbal/eclipse.hpp"
#include "qbal/forces.hpp"
#include "qbal/srp_laws.hpp"
#include "qbal/units.hpp"

namespace qbal {

namespace {

// What the orbit contributes to every arc integral: its shape, mean motion, angles and the SRP
// acceleration's components on the perifocal frame (m/s^2).
struct ArcContext {
  double e, eta, n, a_m;
  double sin_i, cos_i, sin_g, cos_g;
  double f_p, f_q, f_w;
};

// The integrals over an arc of eccentric anomaly that the five averaged rates are made of, for a
// constant force F, lengths in units of a. With r(E) = (cos E - e) P + eta sin E Q and dM = (1 - e cos E) dE:
//   i_p, i_q: the integral of r dM (its cross product with F is the change of angular momentum);
//   k_p, k_q: the integral of r (F . dr/dE) dE; rfr: r (F . r); r2: |r|^2; fr: F . r.
// The change of the eccentricity vector is the integral of [2 r (F.v) - v (F.r) - F (r.v)] dt / mu
// = [3 k - rfr - F r2 / 2] / mu, and of the energy F . (change of r): the last three terms are
// exact differentials, so that an arc's integral needs only its end values.
struct ArcMoments {
  double i_p = 0, i_q = 0, k_p = 0, k_q = 0, rfr_p = 0, rfr_q = 0, r2 = 0, fr = 0;

  ArcMoments& operator+=(const ArcMoments& m) {
    i_p += m.i_p, i_q += m.i_q, k_p += m.k_p, k_q += m.k_q, rfr_p += m.rfr_p, rfr_q += m.rfr_q, r2 += m.r2, fr += m.fr;
    return *this;
  }
  ArcMoments scaled(double w) const { return {w * i_p, w * i_q, w * k_p, w * k_q, w * rfr_p, w * rfr_q, w * r2, w * fr}; }
};

// The antiderivatives at E: an arc's moments are primitive(end) - primitive(begin).
ArcMoments primitive(const ArcContext& c, double ecc) {
  const double ce = std::cos(ecc), se = std::sin(ecc), e = c.e, eta = c.eta;
  const double sin_2e = 2.0 * se * ce, half_s2 = 0.5 * se * se;
  const double r_p = ce - e, r_q = eta * se, fr = c.f_p * r_p + c.f_q * r_q;
  ArcMoments m;
  m.i_p = (1.0 + e * e) * se - e * ecc - e * (0.5 * ecc + 0.25 * sin_2e);
  m.i_q = eta * (-ce - e * half_s2);
  // k = integral of r (F . dr/dE): dr/dE = (-sin E, eta cos E)
  m.k_p = -c.f_p * (half_s2 + e * ce) + c.f_q * eta * (0.5 * ecc + 0.25 * sin_2e - e * se);
  m.k_q = -c.f_p * eta * (0.5 * ecc - 0.25 * sin_2e) + c.f_q * eta * eta * half_s2;
  m.rfr_p = r_p * fr;
  m.rfr_q = r_q * fr;
  m.r2 = (1.0 - e * ce) * (1.0 - e * ce);
  m.fr = fr;
  return m;
}

// d primitive / dE: what a quadrature integrates where the light varies along the arc.
ArcMoments integrand(const ArcContext& c, double ecc) {
  const double ce = std::cos(ecc), se = std::sin(ecc), e = c.e, eta = c.eta;
  const double r_p = ce - e, r_q = eta * se, dr_p = -se, dr_q = eta * ce;
  const double fr = c.f_p * r_p + c.f_q * r_q, dfr = c.f_p * dr_p + c.f_q * dr_q;
  const double dm_de = 1.0 - e * ce;
  return {r_p * dm_de, r_q * dm_de, r_p * dfr, r_q * dfr, dr_p * fr + r_p * dfr, dr_q * fr + r_q * dfr,
          2.0 * e * se * dm_de, dfr};
}

// The time average over one period of the SRP rates accumulated on arcs with these moments.
ElementRates rates_from_moments(const ArcContext& c, const ArcMoments& m) {
  const double per_period = 1.0 / units::two_pi;
  const double n_a = c.n * c.a_m;
  ElementRates r;
  r.a_m_s = per_period * 2.0 * m.fr / c.n;
  // Angular momentum n a^2 eta W changes by the integral of r x F dM / n; its components on the
  // node line and on W x node turn the orbit plane.
  r.h_rad_s = per_period * c.f_w * (c.cos_g * m.i_q + c.sin_g * m.i_p) / (n_a * c.eta * c.sin_i);
  r.i_rad_s = -per_period * c.f_w * (c.sin_g * m.i_q - c.cos_g * m.i_p) / (n_a * c.eta);
  const double de_p = per_period * (3.0 * m.k_p - m.rfr_p - 0.5 * c.f_p * m.r2) / n_a;
  const double de_q = per_period * (3.0 * m.k_q - m.rfr_q - 0.5 * c.f_q * m.r2) / n_a;
  r.e_per_s = de_p;
  r.g_rad_s = de_q / c.e - c.cos_i * r.h_rad_s;
  return r;
}

ElementRates operator-(ElementRates x, const ElementRates& y) {
  x.a_m_s -= y.a_m_s;
  x.e_per_s -= y.e_per_s;
  x.i_rad_s -= y.i_rad_s;
  x.h_rad_s -= y.h_rad_s;
  x.g_rad_s -= y.g_rad_s;
  return x;
}

// The sunlit secular rates. h and g are the law of srp_laws.hpp; e and i follow from the same
// averages over mean anomaly (the moments above over a whole revolution: i_p = -3 pi e, i_q = 0,
// k = pi eta (F_q, -F_p)); a does not move, as a constant force does no work over a closed orbit.
struct SunTrig {
  double cos_th, sin_th;
};

ElementRates sunlit_rates(const Orbit& orbit, const OrbitAngles<double>& angles, const ArcContext& c,
                          const SrpRates<double>& hg, const SunTrig& sun_trig) {
  const double scale = 1.5 / (c.n * c.a_m);
  ElementRates rates;
  rates.e_per_s = scale * c.eta * c.f_q;
  rates.i_rad_s = -scale * orbit.e * angles.cos_g * c.f_w / c.eta;
  // SunLinear::at(th), with the sines of th the sun direction was made of.
  rates.h_rad_s = hg.hdot.cos_coeff * sun_trig.cos_th + hg.hdot.sin_coeff * sun_trig.sin_th;
  rates.g_rad_s = hg.gdot.cos_coeff * sun_trig.cos_th + hg.gdot.sin_coeff * sun_trig.sin_th;
  return rates;
}

ArcContext arc_context(const Orbit& orbit, const OrbitAngles<double>& angles, const PerifocalFrame<double>& frame,
                       double eta, double mean_motion_rad_s, const Eigen::Vector3d& accel) {
  return {orbit.e,      eta,          mean_motion_rad_s,  orbit.a_m,          angles.sin_i,      angles.cos_i,
          angles.sin_g, angles.cos_g, accel.dot(frame.p), accel.dot(frame.q), accel.dot(frame.w)};
}

// What the sun's longitude th sets: its direction, the trigonometry the sunlit law is linear in,
// and the SRP acceleration's components on the orbit's frame.
struct SunAt {
  Eigen::Vector3d direction;
  SunTrig trig;
  ArcContext context;
};
SunAt sun_at(const Orbit& orbit, const OrbitAngles<double>& angles, const PerifocalFrame<double>& frame, double eta,
             double mean_motion_rad_s, const Environment& env, double sun_longitude_rad) {
  const Eigen::Vector3d direction = sun_direction(sun_longitude_rad, env.obliquity_rad);
  return {direction,
          {std::cos(sun_longitude_rad), std::sin(sun_longitude_rad)},
          arc_context(orbit, angles, frame, eta, mean_motion_rad_s, -env.srp_accel_m_s2 * direction)};
}

}  // namespace

ElementRates srp_arc_rates(const Orbit& orbit, const Environment& env, double sun_longitude_rad, double begin_E_rad,
                           double end_E_rad) {
  const auto angles = orbit_angles(orbit);
  const ArcContext c = arc_context(orbit, angles, perifocal_frame(angles), std::sqrt(1.0 - orbit.e * orbit.e),
                                   mean_motion(orbit.a_m, env.mu_m3_s2), srp_accel(sun_longitude_rad, env));
  ArcMoments m = primitive(c, end_E_rad);
  m += primitive(c, begin_E_rad).scaled(-1.0);
  return rates_from_moments(c, m);
}

SrpElementRatesResult secular_srp_element_rates(const Orbit& orbit, const Environment& env, double sun_longitude_rad,
                                                ShadowModel shadow) {
  return OrbitSrpRates(orbit, env, shadow).at(sun_longitude_rad);
}

OrbitSrpRates::OrbitSrpRates(const Orbit& orbit, const Environment& env, ShadowModel shadow)
    : orbit_(orbit),
      env_(env),
      shadow_(shadow),
      angles_(orbit_angles(orbit)),
      frame_(perifocal_frame(angles_)),
      eta_(std::sqrt(1.0 - orbit.e * orbit.e)),
      mean_motion_rad_s_(mean_motion(orbit.a_m, env.mu_m3_s2)),
      sunlit_hg_(secular_srp_rates(orbit, angles_, eta_, mean_motion_rad_s_, obliquity_trig(env), env)) {}

SrpElementRatesResult OrbitSrpRates::at(double sun_longitude_rad) const {
  if (shadow_ == ShadowModel::none) return {sunlit(sun_longitude_rad), 0.0};
  return with_eclipse(sun_longitude_rad).result;
}

EclipseGeometry OrbitSrpRates::eclipse(double sun_longitude_rad) const {
  return locate_eclipse(orbit_, frame_, sun_direction(sun_longitude_rad, env_.obliquity_rad), env_, shadow_);
}

ElementRates OrbitSrpRates::sunlit(double sun_longitude_rad) const {
  const SunAt sun = sun_at(orbit_, angles_, frame_, eta_, mean_motion_rad_s_, env_, sun_longitude_rad);
  return sunlit_rates(orbit_, angles_, sun.context, sunlit_hg_, sun.trig);
}

OrbitSrpRates::WithEclipse OrbitSrpRates::with_eclipse(double sun_longitude_rad) const {
  const SunAt sun = sun_at(orbit_, angles_, frame_, eta_, mean_motion_rad_s_, env_, sun_longitude_rad);
  const ArcContext& c = sun.context;
  const ElementRates sunlit = sunlit_rates(orbit_, angles_, c, sunlit_hg_, sun.trig);
  // The whole-orbit law minus what the shadow takes away: umbra arcs in closed form, penumbra
  // arcs by quadrature of the same integrands weighted by the occulted part of the sun's disk.
  WithEclipse out{{}, locate_eclipse(orbit_, frame_, sun.direction, env_, shadow_)};
  ArcMoments dark;
  for (const LightArc& arc : out.eclipse.arcs()) {
    if (arc.light == Illumination::umbra) {
      dark += primitive(c, arc.end_E_rad);
      dark += primitive(c, arc.begin_E_rad).scaled(-1.0);
    } else if (arc.light == Illumination::penumbra) {
      for_each_penumbra_node(arc.begin_E_rad, arc.end_E_rad, [&](double ecc, double w) {
        const double occulted = 1.0 - sunlit_fraction(position_at_eccentric_anomaly(orbit_, frame_, ecc), sun.direction,
                                                      env_.earth_radius_m, shadow_);
        dark += integrand(c, ecc).scaled(w * occulted);
      });
    }
  }
  out.result = {sunlit - rates_from_moments(c, dark), out.eclipse.shadow_fraction};
  return out;
}

}  // namespace qbal
