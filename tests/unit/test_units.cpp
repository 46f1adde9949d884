// units.hpp: the edge conversions, and the continuation of an angle sampled along a drift.
#include <gtest/gtest.h>

#include "qbal/units.hpp"

namespace {

using qbal::units::continued_angle;
using qbal::units::two_pi;

TEST(Units, ConversionsAreInverse) {
  EXPECT_DOUBLE_EQ(qbal::units::rad_to_deg(qbal::units::deg_to_rad(231.0)), 231.0);
  EXPECT_DOUBLE_EQ(qbal::units::m_to_km(qbal::units::km_to_m(6878.0)), 6878.0);
  EXPECT_DOUBLE_EQ(qbal::units::deg_to_rad(180.0), qbal::units::pi);
}

// A node drifting through 2 pi is continued past it (not wrapped back to 0), either way, and by
// as many turns as it takes; within half a turn of the sample before it is left alone (all to the
// rounding of the turns subtracted).
TEST(Units, ContinuedAngleReadsADriftAsALine) {
  EXPECT_NEAR(continued_angle(0.1, two_pi - 0.1), two_pi + 0.1, 1e-12);
  EXPECT_NEAR(continued_angle(two_pi - 0.1, 0.1), -0.1, 1e-12);
  EXPECT_NEAR(continued_angle(0.3, 3.0 * two_pi + 0.2), 3.0 * two_pi + 0.3, 1e-12);
  EXPECT_NEAR(continued_angle(2.0, 1.0), 2.0, 1e-12);
  // In degrees, as propagate's CSV continues them.
  EXPECT_NEAR(continued_angle(5.0, 355.0, 360.0), 365.0, 1e-12);
  EXPECT_NEAR(continued_angle(350.0, 725.0, 360.0), 710.0, 1e-12);
}

}  // namespace
