// The objective (objective.hpp): which path computes it, its peak at the worked point
// (figures from an independent reference and an LP on 4096 samples), and what it refuses.
#include "qbal/objective.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <utility>
#include <vector>

#include "qbal/errors.hpp"
#include "qbal/shadow_peak.hpp"
#include "qbal/units.hpp"
#include "support/worked_point.hpp"

namespace {

using qbal::Element;
using qbal::HeldSet;
using qbal::LawSet;
using qbal::Objective;
using qbal::ShadowModel;

using qbal::testing::worked_orbit;
using qbal::testing::paper_env;

double peak_at_th0(const Objective& objective, LawSet law_set = LawSet::secular) {
  const qbal::ObjectivePeak peak = qbal::objective_peak(objective, law_set, ShadowModel::none, worked_orbit,
                                                        paper_env(), qbal::SunWindow::at(0.0));
  EXPECT_EQ(peak.charge.status, qbal::ChargeStatus::ok);
  return peak.charge.q_C_kg.value_or(NAN);
}

TEST(Objective, WorkedPointPeaksAtOneSunLongitude) {
  // The constant h and g come from the secular law set's closed forms, the reference from the
  // Gauss rates of the actual force: they agree to 2.8e-6 here.
  EXPECT_NEAR(peak_at_th0(Objective::constant(Element::h)) / 2.480077e-5, 1.0, 5e-6);
  EXPECT_NEAR(peak_at_th0(Objective::constant(Element::g)) / 4.7077e-4, 1.0, 1e-4);  // printed to 5 digits
  EXPECT_NEAR(peak_at_th0(Objective::switched(HeldSet{Element::g})) / 1.198696e-4, 1.0, 1e-6);
  EXPECT_NEAR(peak_at_th0(Objective::switched(HeldSet{Element::h, Element::g})) / 1.221544e-4, 1.0, 1e-6);
  EXPECT_NEAR(peak_at_th0(Objective::switched(HeldSet{Element::a, Element::h, Element::g})) / 1.333806e-4, 1.0, 1e-6);
  // The comparison objective is the larger of the two constant charges.
  EXPECT_NEAR(peak_at_th0(Objective::larger_single_element()) / 4.7077e-4, 1.0, 1e-4);
}

TEST(Objective, WorkedPointFullYearHoldingNodeAndPerigee) {
  const qbal::ObjectivePeak peak =
      qbal::objective_peak(Objective{}, LawSet::secular, ShadowModel::none, worked_orbit, paper_env(),
                           qbal::SunWindow::full_year());
  ASSERT_TRUE(peak.charge.q_C_kg);
  EXPECT_NEAR(*peak.charge.q_C_kg / 1.970907e-3, 1.0, 1e-6);
  EXPECT_TRUE(peak.sun_longitude_rad);
}

TEST(Objective, OnlyConstantNodeOrPerigeeChargesWithoutAShadowComeFromTheBalanceLaws) {
  EXPECT_TRUE(qbal::objective_on_balance_laws(Objective::larger_single_element(), ShadowModel::none));
  EXPECT_TRUE(qbal::objective_on_balance_laws(Objective::constant(Element::g), ShadowModel::none));
  EXPECT_FALSE(qbal::objective_on_balance_laws(Objective::constant(Element::a), ShadowModel::none));
  EXPECT_FALSE(qbal::objective_on_balance_laws(Objective::constant(Element::g), ShadowModel::cylindrical));
  EXPECT_FALSE(qbal::objective_on_balance_laws(Objective{}, ShadowModel::none));
}

// With a shadow a constant charge holding h or g comes from shadow_peak.hpp's search. The charge
// profile's own search over the same window (charge_profile.hpp: its own sampling and Brent, the
// charge from a least-squares solve) must find the same peak, and its charge at the sun longitude
// returned must be that peak.
TEST(Objective, WithAShadowAConstantNodeOrPerigeeChargeIsTheChargeProfilesPeak) {
  const qbal::Environment env = paper_env();
  const qbal::Orbit shadow_worked_point = qbal::orbit_from_km_deg(7100.0, 0.05, 45.0, 40.107, 63.025);
  for (const qbal::Orbit& orbit : {worked_orbit, shadow_worked_point}) {
    for (const Element held : {Element::h, Element::g}) {
      SCOPED_TRACE(std::string(qbal::element_key(held)));
      const qbal::ObjectivePeak peak = qbal::objective_peak(Objective::constant(held), LawSet::secular,
                                                            ShadowModel::cylindrical, orbit, env, qbal::SunWindow::full_year());
      ASSERT_TRUE(peak.charge.q_C_kg);
      ASSERT_TRUE(peak.sun_longitude_rad);
      const qbal::ShadowPeakCharges search =
          qbal::shadow_peak_charges(orbit, env, qbal::SunWindow::full_year(), ShadowModel::cylindrical);
      const qbal::ShadowPeak& own = held == Element::h ? search.q_h : search.q_g;
      EXPECT_EQ(*peak.charge.q_C_kg, own.q_C_kg);
      EXPECT_EQ(*peak.sun_longitude_rad, own.theta_rad);
      const qbal::ChargeProfile profile = qbal::peak_charge_profile(
          orbit, env, HeldSet{held}, qbal::ChargeFamily::constant, qbal::SunWindow::full_year(), ShadowModel::cylindrical);
      ASSERT_EQ(profile.status, qbal::ProfileStatus::ok);
      EXPECT_NEAR(*peak.charge.q_C_kg / profile.peak_C_kg, 1.0, 1e-9);
      const qbal::ChargeProfile there = qbal::solve_charge_profile(orbit, env, HeldSet{held}, qbal::ChargeFamily::constant,
                                                                   *peak.sun_longitude_rad, ShadowModel::cylindrical);
      EXPECT_NEAR(there.peak_C_kg / *peak.charge.q_C_kg, 1.0, 1e-12);
    }
  }
}

// A circular orbit: the node's constant charge is defined with a shadow as without one (the
// balance's statuses on both paths), the perigee's is not.
TEST(Objective, OnACircularOrbitTheNodesConstantChargeIsDefinedWithOrWithoutAShadow) {
  const qbal::Orbit circular = qbal::orbit_from_km_deg(7100.0, 0.0, 45.0, 40.0, 0.0);
  for (const ShadowModel shadow : {ShadowModel::none, ShadowModel::cylindrical}) {
    SCOPED_TRACE(std::string(qbal::to_string(shadow)));
    const auto node = qbal::objective_peak(Objective::constant(Element::h), LawSet::secular, shadow, circular, paper_env(),
                                           qbal::SunWindow::full_year());
    EXPECT_EQ(node.charge.status, qbal::ChargeStatus::ok);
    ASSERT_TRUE(node.charge.q_C_kg);
    EXPECT_TRUE(std::isfinite(*node.charge.q_C_kg));
    const auto perigee = qbal::objective_peak(Objective::constant(Element::g), LawSet::secular, shadow, circular,
                                              paper_env(), qbal::SunWindow::full_year());
    EXPECT_EQ(perigee.charge.status, qbal::ChargeStatus::circular_orbit);
    EXPECT_FALSE(perigee.charge.q_C_kg);
  }
}

TEST(Objective, RefusalsNameTheFieldAndWhy) {
  const auto field_of = [](const Objective& objective, LawSet law_set, ShadowModel shadow) -> std::string {
    try {
      qbal::validate(objective, law_set, shadow);
    } catch (const qbal::InputError& e) {
      return e.field();
    }
    return "accepted";
  };
  EXPECT_EQ(field_of(Objective{}, LawSet::secular, ShadowModel::conical), "accepted");
  EXPECT_EQ(field_of(Objective{HeldSet{Element::h, Element::g}, qbal::ChargeFamily::constant, false}, LawSet::secular,
                     ShadowModel::none),
            "hold");
  EXPECT_EQ(field_of(Objective::switched(HeldSet{Element::a, Element::e, Element::i}), LawSet::secular,
                     ShadowModel::none),
            "hold");
  EXPECT_EQ(field_of(Objective{}, LawSet::paper, ShadowModel::none), "model");
  EXPECT_EQ(field_of(Objective::constant(Element::h), LawSet::paper, ShadowModel::cylindrical), "model");
  EXPECT_EQ(field_of(Objective::constant(Element::h), LawSet::paper, ShadowModel::none), "accepted");
}

TEST(Objective, DescriptionsNeverSayThatOneConstantChargeHoldsBoth) {
  EXPECT_EQ(qbal::describe(Objective{}), "the peak of the switched charge holding h and g");
  EXPECT_NE(qbal::describe(Objective::larger_single_element()).find("no single charge holds both"),
            std::string::npos);
}

// The old names are refused with what they became, in the spelling of where they were written;
// both spellings come from one table, so they name the same objective.
TEST(Objective, FormerNamesSayWhatTheyBecameInBothSpellings) {
  using qbal::ObjectiveSpelling;
  EXPECT_EQ(qbal::former_objective_name("peak_q_h", ObjectiveSpelling::key), "\"constant:h\", its new name");
  EXPECT_EQ(qbal::former_objective_name("peak_q_g", ObjectiveSpelling::problem_file),
            "hold = [\"g\"] with charge = \"constant\", its new form");
  EXPECT_EQ(qbal::former_objective_name("peak_q", ObjectiveSpelling::key),
            "\"larger_single_element_charge\", its new name: no single charge holds h and g at once "
            "(\"switched:h+g\", the default, is the history that does)");
  EXPECT_EQ(qbal::former_objective_name("peak_q", ObjectiveSpelling::problem_file),
            "minimize = \"larger_single_element_charge\", its new form: no single charge holds h and g at once "
            "(hold = [\"h\", \"g\"] with charge = \"switched\", the default, is the history that does)");
  EXPECT_FALSE(qbal::former_objective_name("constant:h", ObjectiveSpelling::key).has_value());
  for (const char* former : {"peak_q", "peak_q_h", "peak_q_g"}) {
    try {
      qbal::parse_objective(former, "--objective");
      ADD_FAILURE() << former << " was accepted";
    } catch (const qbal::InputError& e) {
      EXPECT_EQ(e.field(), "--objective");
      EXPECT_EQ(e.allowed(), qbal::former_objective_name(former, ObjectiveSpelling::key)) << former;
    }
  }
}

// A key joins its elements with '+' (it is one field of a CSV file): commas and spaces are refused,
// not read as another spelling of the same set.
TEST(Objective, KeysWithCommasOrSpacesAreRefused) {
  for (const char* bad : {"switched:h,g", "switched:h, g", "switched:h + g", "switched: h+g", "constant:h "}) {
    try {
      qbal::parse_objective(bad, "objective");
      ADD_FAILURE() << bad << " was accepted";
    } catch (const qbal::InputError& e) {
      EXPECT_EQ(e.field(), "objective");
      EXPECT_EQ(e.value(), bad);
      EXPECT_NE(e.allowed().find("joins its elements with '+'"), std::string::npos) << e.allowed();
    }
  }
  EXPECT_EQ(qbal::parse_objective("switched:h+g", "objective"), Objective{});
}

// A key's set is refused in a key's words, naming the key as typed (the problem file's hold and
// charge were named before: "hold = h,g ... with charge = \"constant\"").
TEST(Objective, AKeysHeldSetIsRefusedInAKeysWords) {
  const std::vector<std::pair<const char*, const char*>> bad{
      {"constant:h+g", "exactly one element after \"constant:\""}, {"switched:a+e+i", "a set without all of a, e and i"}};
  for (const auto& [key, why] : bad) {
    try {
      qbal::parse_objective(key, "--objective");
      ADD_FAILURE() << key << " was accepted";
    } catch (const qbal::InputError& e) {
      EXPECT_EQ(e.field(), "--objective");
      EXPECT_EQ(e.value(), key);
      EXPECT_TRUE(e.allowed().starts_with(why)) << e.allowed();
      EXPECT_EQ(e.allowed().find("charge = "), std::string::npos) << e.allowed();
    }
  }
}

}  // namespace
