#include "help_format.hpp"

#include <algorithm>
#include <cctype>
#include <sstream>
#include <vector>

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

namespace {

std::vector<std::string_view> lines_of(std::string_view text) {
  std::vector<std::string_view> lines;
  for (std::size_t start = 0; start <= text.size();) {
    const std::size_t end = std::min(text.find('\n', start), text.size());
    lines.push_back(text.substr(start, end - start));
    start = end + 1;
  }
  return lines;
}

bool indented(std::string_view line) { return !line.empty() && line.front() == ' '; }

// Whether the text's line break between `line` and `next` stays (see reflow).
bool hard_break(std::string_view line, std::string_view next) {
  if (line.empty() || next.empty() || indented(line) || indented(next)) return true;
  const char last = line[line.find_last_not_of(' ')];  // not indented, so not all spaces
  return last == '.' || last == ':' || next.front() == '-';
}

// One paragraph (no line break, not indented) broken at spaces into lines of at most `width`; a
// run of spaces at a break goes with the break.
void fill_paragraph(std::string& out, std::string_view paragraph, std::size_t width) {
  const auto skip_spaces = [&] { paragraph.remove_prefix(std::min(paragraph.find_first_not_of(' '), paragraph.size())); };
  while (paragraph.size() > width) {
    std::size_t cut = paragraph.rfind(' ', width);
    if (cut == std::string_view::npos) cut = paragraph.find(' ', width);  // one long word
    if (cut == std::string_view::npos) break;
    const std::string_view line = paragraph.substr(0, cut);
    out += line.substr(0, line.find_last_not_of(' ') + 1);
    out += '\n';
    paragraph.remove_prefix(cut);
    skip_spaces();
  }
  out += paragraph;
}

}  // namespace

std::string reflow(std::string_view text, std::size_t width) {
  const std::vector<std::string_view> lines = lines_of(text);
  std::string out, paragraph;
  for (std::size_t k = 0; k < lines.size(); ++k) {
    paragraph += lines[k];
    const bool last = k + 1 == lines.size();
    if (!last && !hard_break(lines[k], lines[k + 1])) {
      paragraph.erase(paragraph.find_last_not_of(' ') + 1);
      paragraph += ' ';
      continue;
    }
    if (indented(paragraph)) out += paragraph;
    else fill_paragraph(out, paragraph, width);
    paragraph.clear();
    if (!last) out += '\n';
  }
  return out;
}

std::string QbalHelpFormatter::make_description(const CLI::App* app) const {
  return reflow(CLI::Formatter::make_description(app), width_);
}

std::string QbalHelpFormatter::make_footer(const CLI::App* app) const {
  return reflow(CLI::Formatter::make_footer(app), width_);
}

std::string QbalHelpFormatter::make_subcommand(const CLI::App* sub) const {
  std::stringstream out;
  CLI::detail::format_help(out, sub->get_display_name(true), verb_summary(sub->get_description()), get_column_width());
  return out.str();
}

std::string QbalHelpFormatter::make_option(const CLI::Option* opt, bool is_positional) const {
  const std::string name = make_option_name(opt, is_positional) + make_option_opts(opt);
  const std::size_t room = width_ > get_column_width() ? width_ - get_column_width() : 1;
  const std::string description = reflow(make_option_desc(opt), room);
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
