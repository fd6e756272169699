#pragma once
// How every CSV table of a run directory writes its numbers (docs/output.md,
// "Numbers in the CSV tables"): each double as the shortest decimal text that
// reads back to the same double (fmt's "{}"), so that a table read with
// strtod or numpy gives back exactly the values the stage computed.
#include <fmt/format.h>

#include <initializer_list>
#include <iterator>
#include <string>

namespace cvd {

// Appends v as a CSV cell: shortest round-trip text ("0.1", "1e-20", "nan").
inline void append_csv_number(std::string& out, double v) { fmt::format_to(std::back_inserter(out), "{}", v); }

// Appends one row of a table: the values comma-separated, then a newline.
inline void append_csv_row(std::string& out, std::initializer_list<double> values) {
  const char* separator = "";
  for (const double v : values) {
    out += separator;
    append_csv_number(out, v);
    separator = ",";
  }
  out += '\n';
}

}  // namespace cvd
