#pragma once
// How `--help` lays out qbal's verbs and options (CLI11's formatter, two changes). The top-level
// help lists each verb by the first sentence of its description, so that the list fits a screen;
// the whole description, with its example, is the verb's own --help. And an option's description
// never runs into its constraints ("--range TEXT Needs: --sweep" filled the name column exactly).
// Descriptions are reflowed to the formatter's width (reflow below): every line fits it but an
// indented one (an example) or a single word that is wider.
#include <CLI/CLI.hpp>
#include <string>
#include <string_view>

namespace qbal::cli {

// The text up to its first sentence's end (a period before a capital letter or a line break) or
// its first colon before a space or line break, on one line; all of it, on one line, without one.
std::string verb_summary(std::string_view description);

// The widest line `qbal --help` prints (80: it fits any terminal), and a verb's (100, for its
// option table).
inline constexpr std::size_t top_help_width = 80;
inline constexpr std::size_t verb_help_width = 100;

// `text` refilled to lines of at most `width` columns, broken at spaces (a word longer than the
// width stays whole). A line that starts with a space (an example, a list item) is kept as it is,
// on its own line. A line break is kept after an empty line or one that ends a sentence or a lead
// ('.' or ':'), and before an empty line or one that starts with '-' (an option's name); any other
// is a soft break, joined with a space.
std::string reflow(std::string_view text, std::size_t width);

class QbalHelpFormatter : public CLI::Formatter {
 public:
  // Lines of at most `width` columns (but see reflow). main gives each verb one and the top level
  // another.
  explicit QbalHelpFormatter(std::size_t width) : width_(width) {}

  std::string make_subcommand(const CLI::App* sub) const override;
  std::string make_option(const CLI::Option* opt, bool is_positional) const override;
  std::string make_description(const CLI::App* app) const override;
  std::string make_footer(const CLI::App* app) const override;

 private:
  std::size_t width_;
};

}  // namespace qbal::cli
