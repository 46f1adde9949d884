#pragma once
// The fields of the large CSV outputs (results.csv of a batch, a map's cells), appended to one
// buffer: computed numbers in shortest round-trip form, so that the file holds exactly the doubles
// the library returned (but -0, written as 0, equal as a number), and text quoted as RFC 4180 asks. (Coordinates the user typed, and the
// small CSVs of limits and figures, are written with %.12g where they are made.)
#include <fmt/format.h>
#include <optional>
#include <string_view>
#include <type_traits>

namespace qbal {

using CsvBuffer = fmt::memory_buffer;

inline void append_text(CsvBuffer& out, std::string_view text) { out.append(text.data(), text.data() + text.size()); }
// Shortest round-trip: 0.1 as 0.1, 1e-05, 12345678.9; -0 as 0 (number_text.hpp's rule), so that
// a value typed as -0 reads as eval shows it.
void append_number(CsvBuffer& out, double value);
// Nothing for an undefined value: an empty field.
inline void append_optional(CsvBuffer& out, const std::optional<double>& value) {
  if (value) append_number(out, *value);
}
// A field with a comma, a quote or a line break is quoted, its quotes doubled.
void append_csv_text(CsvBuffer& out, std::string_view text);

// Each item as a field followed by a comma: double and optional<double> as numbers, anything
// convertible to string_view as text.
template <class... Items>
void append_fields(CsvBuffer& out, const Items&... items) {
  const auto one = [&](const auto& item) {
    using T = std::decay_t<decltype(item)>;
    if constexpr (std::is_same_v<T, double>) append_number(out, item);
    else if constexpr (std::is_same_v<T, std::optional<double>>) append_optional(out, item);
    else append_csv_text(out, item);
    out.push_back(',');
  };
  (one(items), ...);
}

// Reserves `bytes` for an output of hundreds of megabytes, backed by large pages where the system
// offers them (large_pages.hpp): touching that much fresh memory 4 KiB at a time costs more than
// formatting into it.
void reserve_large(CsvBuffer& out, std::size_t bytes);

}  // namespace qbal
