#pragma once
// Numbers as users type them, on the command line and in CSV fields: one parser, so that every
// front accepts the same spellings. Callers turn a nullopt into an InputError that names their
// field and what it allows.
#include <cstdint>
#include <optional>
#include <string_view>
#include <utility>

namespace qbal {

// `text` without the spaces and tabs at either end.
std::string_view trim(std::string_view text);

// The whole of `text` as a finite double: decimal or exponent notation, an optional leading '+'
// or '-', spaces and tabs around it ignored. nullopt for anything else, including an empty text,
// trailing characters, inf, nan and values beyond the double range.
std::optional<double> parse_finite_number(std::string_view text);

// The whole of `text` as a whole number from 0 to `max` (a count, a seed): decimal digits, an
// optional leading '+', spaces and tabs around it ignored. nullopt for anything else, including a
// '-' (also "-0"), a fraction, an exponent, trailing characters and values above `max`.
std::optional<std::uint64_t> parse_unsigned(std::string_view text, std::uint64_t max);

// "LO:HI" as two finite numbers (each as parse_finite_number takes it); nullopt without exactly
// one colon or when either side is not a number. The order of LO and HI is the caller's to check.
std::optional<std::pair<double, double>> parse_number_range(std::string_view text);

// "X" as {X, X}, or "LO:HI" as parse_number_range takes it: a single value or a span of them
// (a date or a window of sun longitude, a fixed element or a range).
std::optional<std::pair<double, double>> parse_number_or_range(std::string_view text);

// x, with -0 as +0: what every output shows of a number, so that none reads "-0" or
// "-0.000000e+00" (an input typed as -0, a product that underflowed on the negative side).
constexpr double without_negative_zero(double x) { return x + 0.0; }

// An angle typed in degrees, back from radians for output: rounded to 15 significant digits, so
// that 30 deg prints as 30, not 29.999999999999996 (the 16th and 17th digits are the conversion's
// noise), and never as -0. Near the largest double, where rounding up would give inf, the angle
// stays unrounded.
double degrees_shown(double rad);

}  // namespace qbal
