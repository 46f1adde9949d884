#include "csv_fields.hpp"

#include <fmt/compile.h>

#include "large_pages.hpp"
#include "qbal/number_text.hpp"

namespace qbal {

void append_number(CsvBuffer& out, double value) {
  fmt::format_to(fmt::appender(out), FMT_COMPILE("{}"), without_negative_zero(value));
}

void append_csv_text(CsvBuffer& out, std::string_view text) {
  if (text.find_first_of(",\"\r\n") == std::string_view::npos) {
    append_text(out, text);
    return;
  }
  out.push_back('"');
  for (const char c : text) {
    if (c == '"') out.push_back('"');
    out.push_back(c);
  }
  out.push_back('"');
}

void reserve_large(CsvBuffer& out, std::size_t bytes) {
  out.reserve(bytes);
  prefer_large_pages(out.data(), out.capacity());
}

}  // namespace qbal
