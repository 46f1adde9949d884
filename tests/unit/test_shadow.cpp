// The shadow models' names (shadow.hpp): what --shadow, [environment] shadow and a batch column read.
#include <gtest/gtest.h>

#include <string>

#include "qbal/errors.hpp"
#include "qbal/shadow.hpp"

namespace {

using qbal::ShadowModel;

TEST(ShadowModel, NamesRoundTrip) {
  EXPECT_EQ(qbal::to_string(ShadowModel::none), "none");
  EXPECT_EQ(qbal::to_string(ShadowModel::cylindrical), "cylindrical");
  EXPECT_EQ(qbal::to_string(ShadowModel::conical), "conical");
  for (const auto m : {ShadowModel::none, ShadowModel::cylindrical, ShadowModel::conical})
    EXPECT_EQ(qbal::parse_shadow_model(qbal::to_string(m)), m);
}

TEST(ShadowModel, UnknownNameNamesTheFieldTheValueAndTheChoices) {
  for (const std::string bad : {"", "Cylindrical", "cone", "none ", "umbra"}) {
    try {
      qbal::parse_shadow_model(bad, "--shadow");
      ADD_FAILURE() << "accepted \"" << bad << "\"";
    } catch (const qbal::InputError& e) {
      EXPECT_EQ(e.field(), "--shadow");
      EXPECT_EQ(e.value(), bad);
      for (const char* choice : {"\"none\"", "\"cylindrical\"", "\"conical\""})
        EXPECT_NE(e.allowed().find(choice), std::string::npos) << e.allowed();
    }
  }
  try {
    qbal::parse_shadow_model("x");
    ADD_FAILURE();
  } catch (const qbal::InputError& e) {
    EXPECT_EQ(e.field(), "shadow");  // the default field name, as problem files spell it
  }
}

}  // namespace
