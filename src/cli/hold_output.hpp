#pragma once
// The charge-profile block of `qbal eval --hold ...`: the least peak, where the charge switches,
// and the drift that remains in the elements not held.
#include "qbal/charge_profile.hpp"

namespace qbal::cli {

// Prints the profile (the one at the window's peak) as text to stdout.
void print_hold_profile(const ChargeProfile& profile);

}  // namespace qbal::cli
