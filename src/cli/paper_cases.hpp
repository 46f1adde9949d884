#pragma once
// The paper's two worked cases (section 7), shared by `qbal eval --preset` and `qbal figures`:
// LEO and GSO, each with its semi-major axis and SRP acceleration, both at i = 45 deg with the
// sun at true longitude 0.
#include <array>
#include <string_view>

namespace qbal::cli {

struct PaperCase {
  std::string_view key;   // as typed after --preset
  std::string_view name;  // as printed
  double a_km;
  double srp_accel_m_s2;
  double i_deg = 45.0;
  double sun_longitude_deg = 0.0;
};

inline constexpr PaperCase paper_leo{"leo", "LEO", 7100.0, 9.2e-5};
inline constexpr PaperCase paper_gso{"gso", "GSO", 42160.0, 4.2e-5};
inline constexpr std::array paper_cases{paper_leo, paper_gso};

}  // namespace qbal::cli
