#include "compare/run_dir_io.hpp"
#include "common/csv_number.hpp"
#include "common/write_failure.hpp"

#include <fmt/format.h>

#include <cerrno>
#include <charconv>
#include <cstring>
#include <iterator>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>

namespace cvd::compare {

const std::vector<std::string> stress_columns = {"x", "y", "z", "s_xx", "s_yy", "s_zz", "s_xy", "s_xz", "s_yz"};
const std::vector<std::string> displacement_columns = {"x", "y", "z", "u_x", "u_y", "u_z"};
const std::vector<std::vector<std::string>> base_traction_headers = {{"x", "y", "t_z", "f_z"}, {"x", "y", "t_z"}};

const std::vector<double>& Table::column(const std::string& name) const {
  for (std::size_t i = 0; i < columns.size(); ++i)
    if (columns[i] == name) return data[i];
  throw InputFileError(fmt::format("{}: no column '{}'", path, name));
}

namespace {
std::vector<std::string> split(const std::string& line) {
  std::vector<std::string> out;
  std::string cell;
  std::istringstream s(line);
  while (std::getline(s, cell, ',')) {
    while (!cell.empty() && (cell.back() == ' ' || cell.back() == '\r')) cell.pop_back();
    std::size_t b = 0;
    while (b < cell.size() && cell[b] == ' ') ++b;
    out.push_back(cell.substr(b));
  }
  if (!line.empty() && line.back() == ',') out.push_back("");
  return out;
}

std::string join(const std::vector<std::string>& v) {
  std::string s;
  for (std::size_t i = 0; i < v.size(); ++i) s += (i ? "," : "") + v[i];
  return s;
}

// One cell of a data row, trimmed of spaces (and a '\r'), as a finite
// double; false if it is none. std::from_chars reads what the writers write
// (shortest round-trip text) exactly and is several times faster than
// strtod, which matters for the million-row maps of a large box.
bool parse_cell(const char* begin, const char* end, double& v) {
  while (begin < end && *begin == ' ') ++begin;
  while (end > begin && (end[-1] == ' ' || end[-1] == '\r')) --end;
  if (begin < end && *begin == '+' && end - begin > 1 && begin[1] != '-' && begin[1] != '+') ++begin;
  if (begin == end) return false;
  const auto [stop, error] = std::from_chars(begin, end, v);
  return error == std::errc() && stop == end && std::isfinite(v);
}

std::string trimmed(const char* begin, const char* end) {
  while (begin < end && *begin == ' ') ++begin;
  while (end > begin && (end[-1] == ' ' || end[-1] == '\r')) --end;
  return std::string(begin, end);
}
}  // namespace

Table read_table(const std::string& path, const std::vector<std::string>& expected) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputFileError(fmt::format("{}: missing or unreadable", path));
  const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  Table t;
  t.path = path;
  const char* p = text.data();
  const char* const text_end = p + text.size();
  auto next_line = [&](const char*& line_end) {
    line_end = static_cast<const char*>(std::memchr(p, '\n', static_cast<std::size_t>(text_end - p)));
    if (!line_end) line_end = text_end;
  };
  const char* line_end = nullptr;
  if (text.empty()) throw InputFileError(fmt::format("{}: empty file (expected header {})", path, join(expected)));
  next_line(line_end);
  const std::string header(p, line_end);
  t.columns = split(header);
  if (t.columns != expected)
    throw InputFileError(fmt::format("{}:1: header '{}' is not the expected '{}'", path, header, join(expected)));
  t.data.assign(expected.size(), {});
  int lineno = 1;
  for (p = line_end < text_end ? line_end + 1 : text_end; p < text_end; p = line_end < text_end ? line_end + 1 : text_end) {
    ++lineno;
    next_line(line_end);
    if (p == line_end || (line_end - p == 1 && *p == '\r')) continue;
    std::size_t c = 0;
    for (const char* cell = p;; ++c) {
      const char* comma = static_cast<const char*>(std::memchr(cell, ',', static_cast<std::size_t>(line_end - cell)));
      const char* cell_end = comma ? comma : line_end;
      double v = 0;
      if (c < expected.size() && !parse_cell(cell, cell_end, v))
        throw InputFileError(fmt::format("{}:{}: column '{}': '{}' is not a finite number", path, lineno, expected[c],
                                         trimmed(cell, cell_end)));
      if (c < expected.size()) t.data[c].push_back(v);
      if (!comma) break;
      cell = comma + 1;
    }
    if (c + 1 != expected.size())
      throw InputFileError(fmt::format("{}:{}: expected {} values, found {}", path, lineno, expected.size(), c + 1));
  }
  if (t.rows() == 0) throw InputFileError(fmt::format("{}: no data rows", path));
  return t;
}

Table read_table_one_of(const std::string& path, const std::vector<std::vector<std::string>>& accepted) {
  std::ifstream in(path);
  std::string line;
  if (in && std::getline(in, line)) {
    const auto header = split(line);
    for (const auto& a : accepted)
      if (header == a) return read_table(path, a);
  }
  return read_table(path, accepted.front());  // raises the error naming the file
}

ScalarMap stress_map(const Table& t, const std::string& column, double* z) {
  ScalarMap m{t.column("x"), t.column("y"), t.column(column)};
  if (z) {
    const auto& zs = t.column("z");
    for (double v : zs)
      if (std::abs(v - zs[0]) > 1e-6)
        throw InputFileError(fmt::format("{}: not a horizontal plane (z from {} to {})", t.path, zs[0], v));
    *z = zs[0];
  }
  return m;
}

DisplacementSamples displacements(const Table& t) {
  return {t.column("x"), t.column("y"), t.column("z"), t.column("u_x"), t.column("u_y"), t.column("u_z")};
}

nlohmann::json read_json(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw InputFileError(fmt::format("{}: missing or unreadable", path));
  try {
    return nlohmann::json::parse(in);
  } catch (const nlohmann::json::exception& e) {
    throw InputFileError(fmt::format("{}: not valid JSON ({})", path, e.what()));
  }
}

void write_table(const std::string& path, const std::vector<std::string>& columns,
                 const std::vector<std::vector<double>>& data) {
  std::string text = join(columns) + "\n";
  const std::size_t rows = data.empty() ? 0 : data[0].size();
  for (const auto& c : data)
    if (c.size() != rows) throw std::invalid_argument("write_table: columns of different lengths");
  for (std::size_t r = 0; r < rows; ++r) {
    for (std::size_t c = 0; c < data.size(); ++c) {
      if (c) text += ',';
      append_csv_number(text, data[c][r]);
    }
    text += "\n";
  }
  write_text_atomically(path, text);
}

}  // namespace cvd::compare
