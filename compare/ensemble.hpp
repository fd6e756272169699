#pragma once
// Seed ensembles of a study (docs/scenes.md, "Seed ensembles"): the runs of
// one swept value that differ only in their seeds, summarised by the mean
// of each number with its spread. Disorder (vacancies, polydispersity)
// makes every run one draw; base-force correlations reach 10 to 15 d, so
// one seed says little (docs/model.md §8).
#include <filesystem>
#include <vector>

#include <nlohmann/json.hpp>

namespace cvd::compare {

// The mean of n draws, their sample standard deviation (divisor n - 1; 0
// for one draw) and the standard error of the mean, sd / sqrt(n).
struct Spread {
  std::size_t n = 0;
  double mean = 0, sd = 0, sem = 0;
};
Spread spread_of(const std::vector<double>& draws);
nlohmann::json to_json(const Spread& s);

// The same JSON objects of several runs (a study's per-run metrics) as one:
// every number at a path becomes its Spread over the runs that give a
// number there ({"mean", "sd", "sem", "n"}; null where none does), every
// string the count of each value ({"counts": {value: n}}), objects
// recursively over the union of their keys.
nlohmann::json ensemble_of(const std::vector<nlohmann::json>& runs);

// The mean radial profile of several runs' profile CSVs (r,value,count, as
// compare/ writes them; the same r in every run): writes `out` with the
// columns r, mean, sd, sem, n. Throws std::runtime_error when a file does
// not read or the runs' radii differ.
void write_mean_profile(const std::vector<std::filesystem::path>& profiles, const std::filesystem::path& out);

}  // namespace cvd::compare
