// The shared reader of the CSV tables (python/cvd_io read_csv, which the
// report and study scripts import) against the C++ side of the same files:
// a table written by compare::write_table (the writer of compare/*.csv) must
// read back, value for value, as the doubles glibc's strtod makes of the
// written text (compare::read_table), bit for bit, and those must be the
// doubles it was written from (docs/output.md: every CSV writer writes the
// shortest text that reads back exactly); and a table carrying 17
// significant digits, enough to name every double, must give back exactly
// the doubles it was written from. Python reports each value as float.hex(),
// which strtod parses without rounding.
#include <fmt/format.h>
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <limits>
#include <sstream>
#include <string>
#include <vector>

#include "compare/run_dir_io.hpp"
#include "tests/support/test_support.hpp"

namespace {

namespace fs = std::filesystem;
using cvd::testing_support::run_command;

// Values with 17 significant digits, across the range: the smallest normal
// number, the largest, one ulp above 1, and some that no short decimal names
// (no subnormal: strtod reports those as an underflow, which read_table refuses).
const std::vector<double> values = {0.1,
                                    1.0 / 3.0,
                                    -M_PI * 1e5,
                                    std::nextafter(1.0, 2.0),
                                    6.02214076e23 * (1 + 0x1p-50),
                                    -2.718281828459045e-300,
                                    std::numeric_limits<double>::min(),
                                    std::numeric_limits<double>::max(),
                                    123456.78901234567,
                                    -1.2345678901234567e-4};

fs::path work_dir() {
  const fs::path d = fs::temp_directory_path() / fmt::format("cvd_csv_precision_{}", ::getpid());
  fs::create_directories(d);
  return d;
}

// The values of every column of PATH in order, as the shared reader gives them.
std::vector<double> read_by_python(const fs::path& path) {
  const auto r = run_command(fmt::format(
      "PYTHONPATH={}/python {} -c 'import sys, cvd_io; t = cvd_io.read_csv(sys.argv[1]); "
      "print(\" \".join(v.hex() for c in t for v in t[c].tolist()))' {}",
      CVD_SOURCE_DIR, CVD_PYTHON, path.string()));
  EXPECT_EQ(r.status, 0) << r.output;
  std::vector<double> out;
  std::istringstream in(r.output);
  for (std::string word; in >> word;) out.push_back(std::strtod(word.c_str(), nullptr));
  return out;
}

// Two columns: the first half of the values, then the second.
std::vector<std::vector<double>> two_columns() {
  const auto half = static_cast<std::ptrdiff_t>(values.size() / 2);
  return {{values.begin(), values.begin() + half}, {values.begin() + half, values.end()}};
}

TEST(SharedCsvReader, ReadsTheWritersTextAsStrtodDoes) {
  const fs::path dir = work_dir(), path = dir / "written.csv";
  cvd::compare::write_table(path.string(), {"a", "b"}, two_columns());
  const cvd::compare::Table t = cvd::compare::read_table(path.string(), {"a", "b"});
  const std::vector<double> by_python = read_by_python(path);
  ASSERT_EQ(by_python.size(), values.size());
  for (std::size_t k = 0; k < values.size(); ++k) {
    const double by_strtod = t.data[k / t.rows()][k % t.rows()];
    EXPECT_EQ(by_python[k], by_strtod) << fmt::format("{:a} vs {:a}", by_python[k], by_strtod);
    // The writer's shortest round-trip text names the original exactly.
    EXPECT_EQ(by_strtod, values[k]) << fmt::format("{:a} vs {:a}", by_strtod, values[k]);
  }
  fs::remove_all(dir);
}

TEST(SharedCsvReader, SeventeenDigitsRoundTripExactly) {
  const fs::path dir = work_dir(), path = dir / "full.csv";
  const auto columns = two_columns();
  std::string text = "a,b\n";
  for (std::size_t r = 0; r < columns[0].size(); ++r)
    text += fmt::format("{:.17g},{:.17g}\n", columns[0][r], columns[1][r]);
  cvd::compare::write_text_atomically(path.string(), text);
  const std::vector<double> by_python = read_by_python(path);
  ASSERT_EQ(by_python.size(), values.size());
  for (std::size_t k = 0; k < values.size(); ++k)
    EXPECT_EQ(by_python[k], values[k]) << fmt::format("{:a} vs {:a}", by_python[k], values[k]);
  fs::remove_all(dir);
}

}  // namespace
