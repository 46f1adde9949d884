#pragma once
// Numeric options read from the text as typed by the parsers every front uses (number_text.hpp),
// not by CLI11's conversions: those wrap "-1" to 2^64 - 1 for an unsigned option, and read a
// double through long double (strtold), which rounds some decimals twice and misses by one ulp.
// Every count has a ceiling that keeps its allocation in reach.
#include <CLI/CLI.hpp>
#include <cstdint>
#include <string>
#include <string_view>

namespace qbal::cli {

// Seeds are int64 in problem files (TOML integers): the same range on the command line.
inline constexpr std::uint64_t max_seed = 9'223'372'036'854'775'807;
// More worker threads than this is a typo, not a machine (and each one is a stack).
inline constexpr std::uint64_t max_threads = 1024;

// Adds option `flag` to `cmd` bound to `target`. While parsing, its text must be a whole number
// from `lo` to `hi` (parse_unsigned); anything else throws InputError naming the flag, the text as
// typed and "a whole number from LO to HI" followed by `meaning`, e.g. " (0: one per core)".
template <class Integer>
CLI::Option* add_integer_option(CLI::App& cmd, const std::string& flag, Integer& target, const std::string& description,
                                std::uint64_t lo, std::uint64_t hi, const std::string& meaning = "");

// Adds option `flag` to `cmd`: while parsing, its text is read by parse_finite_number into
// `target`; anything else throws InputError naming the flag, the text as typed and `allowed`.
CLI::Option* add_number_option(CLI::App& cmd, const std::string& flag, double& target, const std::string& description,
                               std::string_view allowed);

// The check add_integer_option attaches; `Integer`'s range must hold [lo, hi].
CLI::Validator integer_in(const std::string& flag, std::uint64_t lo, std::uint64_t hi, const std::string& meaning);

template <class Integer>
CLI::Option* add_integer_option(CLI::App& cmd, const std::string& flag, Integer& target, const std::string& description,
                                std::uint64_t lo, std::uint64_t hi, const std::string& meaning) {
  return cmd.add_option(flag, target, description)->check(integer_in(flag, lo, hi, meaning));
}

}  // namespace qbal::cli
