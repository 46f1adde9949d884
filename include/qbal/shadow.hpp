#pragma once
// The Earth's shadow: where along an orbit SRP is switched off, for a sun at true longitude th.
#include <string_view>

namespace qbal {

enum class ShadowModel {
  none,         // always lit: the paper's model
  cylindrical,  // umbra where r . S < 0 and |r x S| < R_E; SRP off there, full elsewhere
  conical,      // umbra and penumbra from the sun's apparent radius; SRP scaled by the lit part of the disk
};

std::string_view to_string(ShadowModel model);
// Throws InputError naming `field` for anything but "none", "cylindrical" or "conical".
ShadowModel parse_shadow_model(std::string_view text, std::string_view field = "shadow");

}  // namespace qbal
