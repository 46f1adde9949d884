#pragma once
// The five Keplerian elements by index, and a rate of each: the one small header every law,
// solver and output names them through (in this order everywhere: a, e, i, h, g).
#include <array>
#include <cstddef>

namespace qbal {

enum class Element : std::size_t { a = 0, e = 1, i = 2, h = 3, g = 4 };
inline constexpr std::size_t element_count = 5;
inline constexpr std::array<Element, element_count> all_elements{Element::a, Element::e, Element::i, Element::h,
                                                                 Element::g};

constexpr std::size_t index(Element element) { return static_cast<std::size_t>(element); }

// A rate of each element, SI: da/dt in m/s, de/dt in 1/s, di/dt, dh/dt and dg/dt in rad/s.
struct ElementRates {
  double a_m_s = 0.0;
  double e_per_s = 0.0;
  double i_rad_s = 0.0;
  double h_rad_s = 0.0;
  double g_rad_s = 0.0;

  double operator[](Element element) const {
    switch (element) {
      case Element::a: return a_m_s;
      case Element::e: return e_per_s;
      case Element::i: return i_rad_s;
      case Element::h: return h_rad_s;
      case Element::g: return g_rad_s;
    }
    return 0.0;  // unreachable: every enumerator is handled
  }
};

}  // namespace qbal
