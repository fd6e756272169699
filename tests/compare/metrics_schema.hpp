#pragma once
// The keys of a metrics.json against the table of docs/comparison.md
// "metrics.json": every key the comparison writes must be documented there,
// in full or through the table's placeholders (<source>, <wall>,
// <reference>, <profile>, <base_profile>, <smoothed>, <shape>, <misfit>,
// <anisotropy>, ...). The table is read from the document, so the check is
// independent of the code that writes the file.
#include <nlohmann/json.hpp>

#include <fstream>
#include <set>
#include <sstream>
#include <string>
#include <vector>

namespace cvd::compare::testing {

// The key paths documented in the first column of the section's tables;
// a cell "`a.b.c`, `.d`" documents a.b.c and a.b.d.
inline std::set<std::string> documented_metrics_keys(const std::string& doc_path) {
  std::ifstream in(doc_path);
  std::stringstream all;
  all << in.rdbuf();
  const std::string text = all.str();
  const std::size_t start = text.find("\n## metrics.json");
  std::set<std::string> keys;
  if (start == std::string::npos) return keys;
  std::istringstream lines(text.substr(start + 1));
  std::string line;
  std::getline(lines, line);  // the heading
  while (std::getline(lines, line)) {
    if (line.rfind("## ", 0) == 0) break;
    if (line.rfind("| `", 0) != 0) continue;
    const std::string cell = line.substr(2, line.find(" | ", 2) - 2);
    std::string base;
    for (std::size_t a = cell.find('`'); a != std::string::npos; a = cell.find('`', a + 1)) {
      const std::size_t b = cell.find('`', a + 1);
      if (b == std::string::npos) break;
      std::string key = cell.substr(a + 1, b - a - 1);
      if (!key.empty() && key[0] == '.') key = base + key;
      else base = key.substr(0, key.rfind('.') == std::string::npos ? 0 : key.rfind('.'));
      keys.insert(key);
      a = b;
    }
  }
  return keys;
}

namespace detail {

inline std::string join(const std::vector<std::string>& s, std::size_t from, std::size_t to) {
  std::string out;
  for (std::size_t i = from; i < to; ++i) out += (i > from ? "." : "") + s[i];
  return out;
}

// The spellings of path s[0..n) the table may use: each segment as it is or
// as the placeholder its position stands for.
inline std::set<std::string> spellings(const std::vector<std::string>& s, std::size_t n) {
  std::set<std::string> out{""};
  for (std::size_t i = 0; i < n; ++i) {
    const std::string parent = i > 0 ? s[i - 1] : "", top = s[0];
    std::vector<std::string> alt{s[i]};
    if (parent == "sources" || (top == "side_walls" && i == 2) || (top == "displacement" && i == 1))
      alt.push_back("<source>");
    if (top == "side_walls" && i == 1) alt.push_back("<wall>");
    if (parent == "references" || parent == "misfit") alt.push_back("<reference>");
    if (top == "timings_seconds" && i == 1) alt.push_back("<stage>");
    if (parent == "compare_parts") alt.push_back("<part>");
    if (top == "versions" && i == 1) alt.push_back("<tool>");
    if ((top == "fem_labels" || top == "fem_constants") && i == 1) alt.push_back("<variant>");
    if (top == "files" && i == 1) alt.push_back("<table>");
    if (top == "verdict" && parent == "misfits") alt.push_back("<continuum>");
    if (s[i] == "smoothed_3d" || s[i] == "smoothed_in_plane") alt.push_back("<smoothed>");
    std::set<std::string> next;
    for (const std::string& p : out)
      for (const std::string& a : alt) next.insert(p.empty() ? a : p + "." + a);
    out.swap(next);
  }
  // A record at one of its documented places: its keys under the record's name.
  std::set<std::string> records;
  for (const std::string& p : out)
    for (const auto& [prefix, name] : std::vector<std::pair<std::string, std::string>>{
             {"base_force.sources.<source>.point_references", "<base_profile>"},
             {"base_force.sources.<source>.smoothed", "<base_profile>"},
             {"base_force.sources.<source>", "<base_profile>"},
             {"plane.sources.<source>", "<profile>"}})
      if (p.rfind(prefix + ".", 0) == 0) {
        records.insert(name + p.substr(prefix.size()));
        if (name == "<base_profile>") records.insert("<profile>" + p.substr(prefix.size()));
      }
  out.insert(records.begin(), records.end());
  return out;
}

inline bool documented(const std::vector<std::string>& s, std::size_t n, const std::set<std::string>& doc) {
  for (const std::string& p : spellings(s, n))
    if (doc.count(p)) return true;
  // A key of a shared object (shape, anisotropy, misfit): the object's own
  // place documented and the key among the object's.
  for (std::size_t k = n - 1; k > 0; --k) {
    const std::string object = s[k - 1];
    const std::string leaf = "." + join(s, k, n);
    const bool misfit_key = k + 1 == n && (s[k] == "relative_l2" || s[k] == "relative_max");
    const std::string name = misfit_key ? "<misfit>"
                             : object == "shape" ? "<shape>"
                             : object == "anisotropy" ? "<anisotropy>"
                                                      : "";
    if (!name.empty() && doc.count(name + leaf) && documented(s, k, doc)) return true;
  }
  return false;
}

inline void collect(const nlohmann::json& j, std::vector<std::string>& path, const std::set<std::string>& doc,
                    std::vector<std::string>& missing) {
  // Copies of other files are documented as a whole.
  const bool copy = !path.empty() && (path.back() == "fitted_in_box" || path.back() == "lattice");
  if (j.is_object() && j.empty()) return;  // no keys
  if (j.is_object() && !copy) {
    for (auto it = j.begin(); it != j.end(); ++it) {
      path.push_back(it.key());
      collect(it.value(), path, doc, missing);
      path.pop_back();
    }
    return;
  }
  if (!documented(path, path.size(), doc)) missing.push_back(join(path, 0, path.size()));
}

}  // namespace detail

// Every key path of metrics (down to its leaves) that the table does not document.
inline std::vector<std::string> undocumented_metrics_keys(const nlohmann::json& metrics,
                                                          const std::set<std::string>& doc) {
  std::vector<std::string> path, missing;
  detail::collect(metrics, path, doc, missing);
  return missing;
}

}  // namespace cvd::compare::testing
