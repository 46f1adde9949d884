#pragma once
// How `--help` lays out qbal's verbs and options (CLI11's formatter, two changes). The top-level
// help lists each verb by the first sentence of its description, so that the list fits a screen;
// the whole description, with its example, is the verb's own --help. And an option's description
// never runs into its constraints ("--range TEXT Needs: --sweep" filled the name column exactly).
#include <CLI/CLI.hpp>
#include <string>
#include <string_view>

namespace qbal::cli {

// The text up to its first sentence's end (a period before a capital letter or a line break) or
// its first colon before a space or line break, on one line; all of it, on one line, without one.
std::string verb_summary(std::string_view description);

class QbalHelpFormatter : public CLI::Formatter {
 public:
  std::string make_subcommand(const CLI::App* sub) const override;
  std::string make_option(const CLI::Option* opt, bool is_positional) const override;
};

}  // namespace qbal::cli
