#include "help_format.hpp"

#include <algorithm>
#include <cctype>
#include <sstream>

namespace qbal::cli {

std::string verb_summary(std::string_view description) {
  std::size_t end = description.size();
  for (std::size_t k = 0; k + 1 < description.size(); ++k) {
    const char next = description[k + 1];
    const char after = k + 2 < description.size() ? description[k + 2] : '\0';
    // A period ends the sentence before a capital or a line's end, not in "et al. 2020".
    const bool sentence_end =
        description[k] == '.' && (next == '\n' || (next == ' ' && std::isupper(static_cast<unsigned char>(after))));
    const bool colon = description[k] == ':' && (next == ' ' || next == '\n');
    if (sentence_end || colon) {
      end = k;
      break;
    }
  }
  std::string summary(description.substr(0, end));
  std::replace(summary.begin(), summary.end(), '\n', ' ');
  return summary;
}

std::string QbalHelpFormatter::make_subcommand(const CLI::App* sub) const {
  std::stringstream out;
  CLI::detail::format_help(out, sub->get_display_name(true), verb_summary(sub->get_description()), get_column_width());
  return out.str();
}

std::string QbalHelpFormatter::make_option(const CLI::Option* opt, bool is_positional) const {
  const std::string name = make_option_name(opt, is_positional) + make_option_opts(opt);
  const std::string description = make_option_desc(opt);
  std::stringstream out;
  // CLI11 starts the description on the next line only when the name overflows its column; a name
  // one short of it left a single space ("--sweep LO:HI" read as one list). Without a description,
  // CLI11 would pad the name with spaces to the column's end.
  constexpr std::size_t indent = 2, least_gap = 2;
  if (description.empty()) return std::string(indent, ' ') + name + "\n";
  if (indent + name.size() + least_gap <= get_column_width())
    CLI::detail::format_help(out, name, description, get_column_width());
  else
    CLI::detail::format_help(out << std::string(indent, ' ') << name << "\n", "", description, get_column_width());
  return out.str();
}

}  // namespace qbal::cli
