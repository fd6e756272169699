#include "dem/lammps_dump.hpp"

#include <fmt/format.h>

#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <unordered_map>

#include "dem/config.hpp"
#include "dem/lammps_deck.hpp"

namespace cvd::dem {

namespace {

[[noreturn]] void fail_at(const std::string& path, long line, const std::string& what) {
  throw DumpError(line > 0 ? fmt::format("{}:{}: {}", path, line, what) : fmt::format("{}: {}", path, what));
}

std::vector<std::string> split(const std::string& line) {
  std::istringstream in(line);
  std::vector<std::string> out;
  for (std::string w; in >> w;) out.push_back(w);
  return out;
}

// A whole token as a finite double; false for anything else.
bool parse_number(const std::string& tok, double& v) {
  if (tok.empty()) return false;
  char* end = nullptr;
  errno = 0;
  v = std::strtod(tok.c_str(), &end);
  return end == tok.c_str() + tok.size() && errno != ERANGE && std::isfinite(v);
}

bool parse_count(const std::string& line, long long& v) {
  const auto w = split(line);
  if (w.size() != 1) return false;
  char* end = nullptr;
  errno = 0;
  v = std::strtoll(w[0].c_str(), &end, 10);
  return end == w[0].c_str() + w[0].size() && errno != ERANGE && v >= 0;
}

// Text lines with their numbers; refuses bytes no text dump holds (a binary dump).
class Lines {
 public:
  explicit Lines(const std::string& path) : path_(path), in_(path, std::ios::binary) {
    if (!in_) fail_at(path, 0, "cannot open the LAMMPS dump");
  }
  bool next(std::string& line) {
    if (!std::getline(in_, line)) return false;
    ++number_;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    for (unsigned char ch : line)
      if (ch < 0x20 && ch != '\t')
        fail_at(path_, number_, "not a LAMMPS text dump (binary data; write the dump as text)");
    return true;
  }
  long number() const { return number_; }

 private:
  const std::string& path_;
  std::ifstream in_;
  long number_ = 0;
};

}  // namespace

std::size_t DumpTable::col(const std::string& name) const {
  for (std::size_t k = 0; k < columns.size(); ++k)
    if (columns[k] == name) return k;
  fail_at(path, header_line, fmt::format("the dump has no column '{}' (columns: {})", name, fmt::join(columns, " ")));
}

bool DumpTable::has(const std::string& name) const {
  for (const auto& c : columns)
    if (c == name) return true;
  return false;
}

void DumpTable::fail(std::size_t r, const std::string& what) const {
  fail_at(path, r < row_line.size() ? row_line[r] : header_line, what);
}

DumpTable read_lammps_dump(const std::string& path) {
  Lines lines(path);
  DumpTable t;
  t.path = path;
  bool have_table = false, have_timestep = false;
  long long count = -1;
  std::string line;
  // An ITEM's one value line (TIMESTEP, NUMBER OF ...).
  auto value_line = [&](const char* item) {
    if (!lines.next(line)) fail_at(path, lines.number(), fmt::format("the file ends after ITEM: {}", item));
  };
  bool skipping = false;  // inside an item whose lines are not needed (BOX BOUNDS, UNITS, ...)
  while (lines.next(line)) {
    if (line.rfind("ITEM:", 0) != 0) {
      if (skipping) continue;
      if (lines.number() == 1) fail_at(path, 1, "not a LAMMPS text dump (expected 'ITEM: TIMESTEP')");
      fail_at(path, lines.number(), "expected an 'ITEM:' line");
    }
    skipping = false;
    if (line.rfind("ITEM: TIMESTEP", 0) == 0) {
      value_line("TIMESTEP");
      long long step = 0;
      if (!parse_count(line, step)) fail_at(path, lines.number(), "expected the timestep, a non-negative integer");
      t.timestep = step;
      have_timestep = true;
      count = -1;
    } else if (line.rfind("ITEM: NUMBER OF", 0) == 0) {
      value_line("NUMBER OF");
      if (!parse_count(line, count)) fail_at(path, lines.number(), "expected the count, a non-negative integer");
    } else if (line.rfind("ITEM: ATOMS", 0) == 0 || line.rfind("ITEM: ENTRIES", 0) == 0) {
      if (!have_timestep) fail_at(path, lines.number(), "a table before any 'ITEM: TIMESTEP'");
      if (count < 0) fail_at(path, lines.number(), "a table without an 'ITEM: NUMBER OF' count before it");
      t.header_line = lines.number();
      auto words = split(line.substr(line.find(':') + 1));
      words.erase(words.begin());  // ATOMS / ENTRIES
      if (words.empty()) fail_at(path, lines.number(), "the table header names no columns");
      for (std::size_t a = 0; a < words.size(); ++a)
        for (std::size_t b = 0; b < a; ++b)
          if (words[a] == words[b]) fail_at(path, lines.number(), fmt::format("column '{}' appears twice", words[a]));
      t.columns = words;
      t.rows.clear();
      t.row_line.clear();
      for (long long r = 0; r < count; ++r) {
        if (!lines.next(line))
          fail_at(path, lines.number(), fmt::format("truncated: the header on line {} announces {} rows, the file "
                                                    "ends after {}", t.header_line, count, r));
        const auto toks = split(line);
        if (toks.size() != t.columns.size())
          fail_at(path, lines.number(), fmt::format("{} values where the header names {} columns", toks.size(),
                                                    t.columns.size()));
        std::vector<double> row(toks.size());
        for (std::size_t k = 0; k < toks.size(); ++k)
          if (!parse_number(toks[k], row[k]))
            fail_at(path, lines.number(), fmt::format("column '{}': '{}' is not a finite number", t.columns[k], toks[k]));
        t.rows.push_back(std::move(row));
        t.row_line.push_back(lines.number());
      }
      have_table = true;
    } else {
      skipping = true;
    }
  }
  if (lines.number() == 0) fail_at(path, 0, "empty file: not a LAMMPS dump");
  if (!have_table) fail_at(path, lines.number(), "no 'ITEM: ATOMS' or 'ITEM: ENTRIES' table in the dump");
  return t;
}

namespace {

// An id column's value in row r as a 1-based index below n, or a DumpError.
std::int32_t index_of(const DumpTable& t, std::size_t r, std::size_t c, std::size_t n, const char* what) {
  const double v = t.rows[r][c];
  if (!(v == std::floor(v)) || v < 1 || v > static_cast<double>(n))
    t.fail(r, fmt::format("{} {} is not an atom id (the atoms dump holds ids 1 to {})", what, v, n));
  return static_cast<std::int32_t>(v) - 1;
}

Vec3 vec_or_zero(const DumpTable& t, const std::vector<double>& row, const char* a, const char* b, const char* c) {
  if (!t.has(a) && !t.has(b) && !t.has(c)) return {0, 0, 0};
  return {row[t.col(a)], row[t.col(b)], row[t.col(c)]};
}

}  // namespace

Snapshot read_lammps_stage(const std::string& dir, const std::string& stage) {
  const auto atoms = read_lammps_dump(dir + "/" + lammps_dump_name(stage, "atoms"));
  Snapshot s;
  s.step = atoms.timestep;
  const std::size_t n = atoms.rows.size();
  if (n == 0) atoms.fail(0, "the atoms dump lists no atoms");
  if (n > static_cast<std::size_t>(INT32_MAX)) atoms.fail(0, "too many atoms");
  const std::size_t id = atoms.col("id"), x = atoms.col("x"), y = atoms.col("y"), z = atoms.col("z");
  const std::size_t radius = atoms.col("radius"), mass = atoms.col("mass");
  s.position.resize(n);
  s.velocity.resize(n);
  s.omega.resize(n);
  s.force.resize(n);
  s.torque.resize(n);
  s.radius.resize(n);
  s.mass.resize(n);
  std::vector<long> seen_on(n, 0);
  for (std::size_t r = 0; r < n; ++r) {
    const auto& row = atoms.rows[r];
    const auto i = static_cast<std::size_t>(index_of(atoms, r, id, n, "id"));
    if (seen_on[i] != 0) atoms.fail(r, fmt::format("atom id {} appears twice (first on line {})", i + 1, seen_on[i]));
    seen_on[i] = atoms.row_line[r];
    s.position[i] = {row[x], row[y], row[z]};
    s.velocity[i] = vec_or_zero(atoms, row, "vx", "vy", "vz");
    s.omega[i] = vec_or_zero(atoms, row, "omegax", "omegay", "omegaz");
    s.force[i] = vec_or_zero(atoms, row, "fx", "fy", "fz");
    s.torque[i] = vec_or_zero(atoms, row, "tqx", "tqy", "tqz");
    if (!(row[radius] > 0)) atoms.fail(r, fmt::format("radius {} is not positive", row[radius]));
    if (!(row[mass] > 0)) atoms.fail(r, fmt::format("mass {} is not positive", row[mass]));
    s.radius[i] = row[radius];
    s.mass[i] = row[mass];
  }

  // Pair contacts: the two atom ids, the normal and the tangential force on
  // the first from the second (the deck's compute property/local and pair/local).
  const auto pairs = read_lammps_dump(dir + "/" + lammps_dump_name(stage, "pairs"));
  const std::size_t pi = pairs.col("c_pair_ids[1]"), pj = pairs.col("c_pair_ids[2]");
  std::size_t f[6];
  for (int k = 0; k < 6; ++k) f[k] = pairs.col(fmt::format("c_pair_force[{}]", k + 1));
  for (std::size_t r = 0; r < pairs.rows.size(); ++r) {
    const auto& row = pairs.rows[r];
    PairContact c;
    c.i = index_of(pairs, r, pi, n, "pair id");
    c.j = index_of(pairs, r, pj, n, "pair id");
    if (c.i == c.j) pairs.fail(r, fmt::format("a contact of atom {} with itself", c.i + 1));
    c.force = {row[f[0]] + row[f[3]], row[f[1]] + row[f[4]], row[f[2]] + row[f[5]]};
    const auto &xi = s.position[c.i], &xj = s.position[c.j];
    c.branch = {xi[0] - xj[0], xi[1] - xj[1], xi[2] - xj[2]};
    c.point = {0.5 * (xi[0] + xj[0]), 0.5 * (xi[1] + xj[1]), 0.5 * (xi[2] + xj[2])};
    s.contacts.push_back(c);
  }

  // Wall contacts: per wall fix f_<wall>[1..8] (tag while in contact, force, point, radius).
  const auto walls = read_lammps_dump(dir + "/" + lammps_dump_name(stage, "walls"));
  const std::size_t wid = walls.col("id");
  std::vector<std::array<std::size_t, 7>> wc(wall_count);
  for (int w = 0; w < wall_count; ++w)
    for (int k = 0; k < 7; ++k) wc[w][k] = walls.col(fmt::format("f_{}[{}]", wall_fix_id(w), k + 1));
  for (std::size_t r = 0; r < walls.rows.size(); ++r) {
    const auto& row = walls.rows[r];
    const auto i = index_of(walls, r, wid, n, "id");
    for (int w = 0; w < wall_count; ++w) {
      const auto& k = wc[w];
      if (row[k[0]] == 0.0) continue;  // the tag column is the atom's id while in contact
      WallContact c;
      c.i = i;
      c.wall = w;
      c.force = {row[k[1]], row[k[2]], row[k[3]]};
      c.point = {row[k[4]], row[k[5]], row[k[6]]};
      const auto& xp = s.position[i];
      c.branch = {xp[0] - c.point[0], xp[1] - c.point[1], xp[2] - c.point[2]};
      s.wall_contacts.push_back(c);
    }
  }
  return s;
}

}  // namespace cvd::dem
