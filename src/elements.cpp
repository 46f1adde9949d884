#include "qbal/elements.hpp"

#include <algorithm>
#include <cmath>
#include <fmt/format.h>
#include <fmt/ranges.h>
#include <string>
#include <vector>

#include "qbal/errors.hpp"
#include "qbal/number_text.hpp"

namespace qbal {

Element parse_element(std::string_view key, std::string_view field) {
  const auto it = std::find_if(element_table.begin(), element_table.end(),
                               [&](const ElementInfo& info) { return info.key == key; });
  if (it != element_table.end()) return it->element;
  std::vector<std::string_view> keys;
  for (const ElementInfo& info : element_table) keys.push_back(info.key);
  throw InputError(std::string(field), std::string(key), fmt::format("one of {}", fmt::join(keys, ", ")));
}

void validate_element(Element element, double lo_si, double hi_si) {
  const ElementInfo& info = element_info(element);
  validate_element_edge(element, info.to_user(lo_si), info.to_user(hi_si));
}

void validate_element_edge(Element element, double lo, double hi) {
  const ElementInfo& info = element_info(element);
  const auto refuse = [&](std::string_view allowed) {
    // A fixed element (lo == hi, NaN included) is shown as one value, as it was typed. Formatted
    // here only: a batch checks five elements a row, a million rows a run.
    const bool fixed = lo == hi || (std::isnan(lo) && std::isnan(hi));
    throw InputError(std::string(info.key), fixed ? format_number(lo) : fmt::format("{}:{}", lo, hi),
                     std::string(allowed));
  };
  if (!info.domain.contains(lo) || !info.domain.contains(hi)) refuse(info.allowed);
  if (lo > hi) refuse("a range [lo, hi] with lo <= hi");
  if (hi - lo > info.domain.max_span)
    refuse(fmt::format("a range [lo, hi] at most {} {} wide", info.domain.max_span, info.unit));
}

double edge_units_shown(Element element, double value_si) {
  return element_info(element).unit == "deg" ? degrees_shown(value_si) : to_edge_units(element, value_si);
}

}  // namespace qbal
