// Gamma_x(M), the Gauss rates per unit charge (lorentz_gauss_rates.hpp), against what shares no
// formula with them: the secular Lorentz law of h and g (lorentz_laws.hpp, a closed form) for
// their averages, and the energy of the Cartesian state for the E - omega_E L_z relation.
#include "qbal/lorentz_gauss_rates.hpp"

#include <gtest/gtest.h>

#include <boost/math/quadrature/gauss_kronrod.hpp>
#include <cmath>
#include <random>

#include <Eigen/Geometry>

#include "qbal/errors.hpp"
#include "qbal/forces.hpp"
#include "qbal/kepler.hpp"
#include "qbal/lorentz_laws.hpp"
#include "support/random_orbits.hpp"

namespace {

using qbal::Element;

double time_average(const qbal::Orbit& o, const qbal::Environment& env, Element x) {
  // Adaptive Gauss-Kronrod over mean anomaly: the average the charge history is judged by.
  const auto f = [&](double m) { return qbal::lorentz_gauss_rates(o, env, m)[x]; };
  return boost::math::quadrature::gauss_kronrod<double, 61>::integrate(f, 0.0, qbal::units::two_pi, 15, 1e-14) /
         qbal::units::two_pi;
}

TEST(LorentzGaussRates, AveragesAreTheSecularLaw) {
  const auto orbits = qbal::test_support::random_orbits(40, 8);
  double worst = 0.0;
  for (const auto& o : orbits) {
    for (const auto dipole : {qbal::DipolePolarity::paper, qbal::DipolePolarity::earth}) {
      qbal::Environment env;
      env.dipole = dipole;
      const auto law = qbal::secular_lorentz_rates_per_charge(o, env);
      const double h = time_average(o, env, Element::h), g = time_average(o, env, Element::g);
      const double scale = std::max(std::abs(law.hdot), std::abs(law.gdot));
      worst = std::max({worst, std::abs(h - law.hdot) / scale, std::abs(g - law.gdot) / scale});
      // The co-rotating dipole does no secular work: <Gamma_a> = 0.
      EXPECT_LE(std::abs(time_average(o, env, Element::a)), 1e-10 * scale * o.a_m);
    }
  }
  std::cout << "largest relative difference of <Gamma_h>, <Gamma_g> from the secular law: " << worst << "\n";
  EXPECT_LE(worst, 1e-10);
}

// d(E - omega_E L_z)/dt = 0 for the actual force at every point: the specific energy and L_z are
// taken from the Cartesian state, their rates from F . v and z . (r x F), and compared with the
// relation's c_a Gamma_a + c_e Gamma_e + c_i Gamma_i.
TEST(LorentzGaussRates, EnergyMomentumRelationHoldsPointwise) {
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> anomaly(0.0, qbal::units::two_pi);
  const auto orbits = qbal::test_support::random_orbits(50, 9);
  for (const auto& o : orbits) {
    const qbal::Environment env;
    const auto c = qbal::energy_momentum_relation(o, env);
    for (int k = 0; k < 8; ++k) {
      const double m = anomaly(rng);
      const auto rates = qbal::lorentz_gauss_rates(o, env, m);
      const auto state = qbal::to_cartesian(o, m, env.mu_m3_s2);
      const Eigen::Vector3d f = qbal::lorentz_accel_per_charge(state.position_m, state.velocity_m_s, env);
      const double power = f.dot(state.velocity_m_s);
      const double lz_rate = state.position_m.cross(f).z();
      // The relation is d(E - wLz) = 0, with d E = c_a-part from a alone: check each side.
      const double relation = c.c_a * rates.a_m_s + c.c_e * rates.e_per_s + c.c_i * rates.i_rad_s;
      const double energy_rate = env.mu_m3_s2 / (2.0 * o.a_m * o.a_m) * rates.a_m_s;
      EXPECT_NEAR(energy_rate, power, 1e-10 * std::abs(power) + 1e-14 * std::abs(env.earth_rotation_rad_s * lz_rate));
      EXPECT_NEAR(power, env.earth_rotation_rad_s * lz_rate, 1e-10 * std::abs(power) + 1e-16);
      EXPECT_LE(std::abs(relation), 1e-9 * std::abs(power) + 1e-12 * std::abs(c.c_i * rates.i_rad_s) + 1e-20);
    }
  }
}

TEST(LorentzGaussRates, MeanAnomalyIsKeplerSolved) {
  const qbal::Orbit o{9000e3, 0.3, 1.0, 0.2, 0.4};
  const qbal::Environment env;
  const double m = 2.0;
  const double ecc = qbal::eccentric_anomaly_from_mean(m, o.e);
  EXPECT_EQ(qbal::lorentz_gauss_rates(o, env, m).g_rad_s,
            qbal::lorentz_gauss_rates_at_eccentric_anomaly(o, qbal::perifocal_frame(o), env, ecc).g_rad_s);
  EXPECT_THROW(qbal::lorentz_gauss_rates(o, env, NAN), qbal::InputError);
}

}  // namespace
