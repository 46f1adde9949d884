#include "qbal/shadow.hpp"

#include <string>

#include "qbal/errors.hpp"

namespace qbal {

std::string_view to_string(ShadowModel model) {
  switch (model) {
    case ShadowModel::none: return "none";
    case ShadowModel::cylindrical: return "cylindrical";
    case ShadowModel::conical: return "conical";
  }
  return "none";  // unreachable: every enumerator is handled
}

ShadowModel parse_shadow_model(std::string_view text, std::string_view field) {
  for (const ShadowModel model : {ShadowModel::none, ShadowModel::cylindrical, ShadowModel::conical})
    if (text == to_string(model)) return model;
  throw InputError(std::string(field), std::string(text),
                   "\"none\" (always lit), \"cylindrical\" (umbra only) or \"conical\" (umbra and penumbra)");
}

}  // namespace qbal
