#include "fem/linear_scaling.hpp"
#include "common/atomic_file.hpp"
#include "common/csv_number.hpp"

#include <fmt/format.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <vector>

namespace cvd::fem {
namespace fs = std::filesystem;

namespace {

std::vector<std::string> split_commas(const std::string& line) {
  std::vector<std::string> out;
  std::size_t start = 0;
  for (std::size_t comma = line.find(','); comma != std::string::npos; comma = line.find(',', start)) {
    out.push_back(line.substr(start, comma - start));
    start = comma + 1;
  }
  out.push_back(line.substr(start));
  return out;
}

void scale_vector(nlohmann::json& v, double factor) {
  for (auto& x : v) x = x.get<double>() * factor;
}

}  // namespace

void write_scaled_csv(const fs::path& from, const fs::path& to, double factor) {
  std::ifstream in(from);
  std::string header;
  if (!in || !std::getline(in, header)) throw std::runtime_error(from.string() + ": cannot read");
  const std::vector<std::string> names = split_commas(header);
  std::vector<bool> scaled(names.size());
  for (std::size_t c = 0; c < names.size(); ++c) scaled[c] = names[c] != "x" && names[c] != "y" && names[c] != "z";
  write_atomically(to.string(), [&](std::FILE* out) {
    fmt::print(out, "{}\n", header);
    std::string line, text;
    std::size_t row = 1;
    while (std::getline(in, line)) {
      ++row;
      const std::vector<std::string> cells = split_commas(line);
      if (cells.size() != names.size())
        throw std::runtime_error(fmt::format("{}: line {} has {} columns, the header {}", from.string(), row,
                                             cells.size(), names.size()));
      text.clear();
      for (std::size_t c = 0; c < cells.size(); ++c) {
        if (c) text += ',';
        if (!scaled[c]) {
          text += cells[c];  // a coordinate, as the solve wrote it
          continue;
        }
        char* end = nullptr;
        const double v = std::strtod(cells[c].c_str(), &end);
        if (end == cells[c].c_str() || *end != '\0')
          throw std::runtime_error(fmt::format("{}: line {}, column {}: '{}' is not a number", from.string(), row,
                                               names[c], cells[c]));
        append_csv_number(text, v * factor);
      }
      text += '\n';
      std::fwrite(text.data(), 1, text.size(), out);
    }
  });
}

void write_scaled_stage(const fs::path& from, const fs::path& to, double factor, double force,
                        const std::string& scene_hash, nlohmann::json provenance) {
  const auto t0 = std::chrono::steady_clock::now();
  nlohmann::json summary;
  {
    std::ifstream in(from / "summary.json");
    if (!in) throw std::runtime_error((from / "summary.json").string() + ": cannot read");
    try {
      summary = nlohmann::json::parse(in);
    } catch (const nlohmann::json::exception& e) {
      throw std::runtime_error((from / "summary.json").string() + ": " + e.what());
    }
  }
  for (const auto& entry : fs::directory_iterator(from)) {
    const fs::path name = entry.path().filename();
    if (!entry.is_regular_file() || name == "summary.json") continue;
    if (name.extension() == ".csv")
      write_scaled_csv(entry.path(), to / name, factor);
    else if (name.extension() == ".msh" || name.extension() == ".geo" || name.string() == "box.msh.log")
      fs::copy_file(entry.path(), to / name);  // the mesh does not depend on the force
    // solution.pvtu and its pieces: not written (summary.json says which to scale)
  }
  try {
    summary["scene_hash"] = scene_hash;
    summary["load"]["force"] = force;
    scale_vector(summary["load"]["applied"], factor);
    for (auto& r : summary["reaction_force"]) scale_vector(r, factor);
    scale_vector(summary["total_reaction_force"], factor);
  } catch (const nlohmann::json::exception& e) {
    throw std::runtime_error((from / "summary.json").string() + ": not a FEM summary (" + e.what() + ")");
  }
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  provenance["factor"] = factor;
  provenance["solution"] = "solution.pvtu not written: the source's, times factor";
  summary["scaled_from"] = provenance;
  summary["times_seconds"] = {{"scaling", seconds}};
  summary["cpu_seconds"] = {{"scaling", seconds}};
  summary["solver_seconds"] = 0.0;
  std::ofstream out(to / "summary.json");
  out << summary.dump(2) << "\n";
  if (!out.flush()) throw std::runtime_error("cannot write " + (to / "summary.json").string());
}

}  // namespace cvd::fem
