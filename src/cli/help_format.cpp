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

std::string QbalHelpFormatter::make_option_opts(const CLI::Option* opt) const {
  // The space keeps a name column filled to its last character apart from the description: CLI11
  // starts the description on the next line only when the column overflows.
  return CLI::Formatter::make_option_opts(opt) + " ";
}

}  // namespace qbal::cli
