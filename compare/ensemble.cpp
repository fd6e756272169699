#include "compare/ensemble.hpp"
#include "common/atomic_file.hpp"
#include "common/csv_number.hpp"

#include <fmt/format.h>

#include <cmath>
#include <fstream>
#include <map>
#include <set>
#include <sstream>
#include <stdexcept>
#include <string>

namespace cvd::compare {
namespace fs = std::filesystem;

Spread spread_of(const std::vector<double>& draws) {
  Spread s;
  s.n = draws.size();
  if (s.n == 0) return s;
  for (double x : draws) s.mean += x;
  s.mean /= static_cast<double>(s.n);
  if (s.n < 2) return s;
  double squares = 0;
  for (double x : draws) squares += (x - s.mean) * (x - s.mean);
  s.sd = std::sqrt(squares / static_cast<double>(s.n - 1));
  s.sem = s.sd / std::sqrt(static_cast<double>(s.n));
  return s;
}

nlohmann::json to_json(const Spread& s) { return {{"mean", s.mean}, {"sd", s.sd}, {"sem", s.sem}, {"n", s.n}}; }

nlohmann::json ensemble_of(const std::vector<nlohmann::json>& runs) {
  bool any_object = false, any_number = false, any_string = false;
  for (const auto& r : runs) {
    any_object |= r.is_object();
    any_number |= r.is_number();
    any_string |= r.is_string();
  }
  if (any_object) {
    std::set<std::string> keys;
    for (const auto& r : runs)
      if (r.is_object())
        for (auto it = r.begin(); it != r.end(); ++it) keys.insert(it.key());
    nlohmann::json out = nlohmann::json::object();
    for (const std::string& k : keys) {
      std::vector<nlohmann::json> at;
      for (const auto& r : runs)
        if (r.is_object() && r.contains(k)) at.push_back(r[k]);
      out[k] = ensemble_of(at);
    }
    return out;
  }
  if (any_number) {
    std::vector<double> draws;
    for (const auto& r : runs)
      if (r.is_number()) draws.push_back(r.get<double>());
    return to_json(spread_of(draws));
  }
  if (any_string) {
    std::map<std::string, int> counts;
    for (const auto& r : runs)
      if (r.is_string()) ++counts[r.get<std::string>()];
    return {{"counts", counts}};
  }
  return nullptr;
}

namespace {

struct ProfileRows {
  std::vector<double> r, value;
};

ProfileRows read_profile(const fs::path& file) {
  std::ifstream in(file);
  std::string line;
  if (!in || !std::getline(in, line)) throw std::runtime_error(file.string() + ": cannot read");
  if (line.rfind("r,value", 0) != 0) throw std::runtime_error(file.string() + ": not a profile (r,value,...)");
  ProfileRows rows;
  std::size_t number = 1;
  while (std::getline(in, line)) {
    ++number;
    std::istringstream cells(line);
    std::string r, v;
    if (!std::getline(cells, r, ',') || !std::getline(cells, v, ','))
      throw std::runtime_error(fmt::format("{}: line {}: expected r,value", file.string(), number));
    try {
      rows.r.push_back(std::stod(r));
      rows.value.push_back(std::stod(v));
    } catch (const std::exception&) {
      throw std::runtime_error(fmt::format("{}: line {}: not numbers", file.string(), number));
    }
  }
  return rows;
}

}  // namespace

void write_mean_profile(const std::vector<fs::path>& profiles, const fs::path& out) {
  if (profiles.empty()) throw std::runtime_error("no profiles to average into " + out.string());
  std::vector<ProfileRows> runs;
  for (const fs::path& p : profiles) runs.push_back(read_profile(p));
  for (std::size_t k = 1; k < runs.size(); ++k)
    if (runs[k].r != runs[0].r)
      throw std::runtime_error(fmt::format("{} and {}: the profiles' radii differ; an ensemble needs one grid",
                                           profiles[0].string(), profiles[k].string()));
  std::string text = "r,mean,sd,sem,n\n";
  for (std::size_t row = 0; row < runs[0].r.size(); ++row) {
    std::vector<double> draws;
    for (const auto& run : runs) draws.push_back(run.value[row]);
    const Spread s = spread_of(draws);
    append_csv_row(text, {runs[0].r[row], s.mean, s.sd, s.sem, static_cast<double>(s.n)});
  }
  write_text_atomically(out.string(), text);
}

}  // namespace cvd::compare
