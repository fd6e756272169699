#include "app/toml_section.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>

#include "app/errors.hpp"

namespace cvd::app {

namespace {
const char* type_name(const toml::node& n) {
  switch (n.type()) {
    case toml::node_type::table: return "a table";
    case toml::node_type::array: return "an array";
    case toml::node_type::string: return "a string";
    case toml::node_type::integer: return "an integer";
    case toml::node_type::floating_point: return "a floating-point number";
    case toml::node_type::boolean: return "a boolean";
    case toml::node_type::date: return "a date";
    case toml::node_type::time: return "a time";
    case toml::node_type::date_time: return "a date-time";
    default: return "nothing";
  }
}
}  // namespace

std::size_t edit_distance(std::string_view a, std::string_view b) {
  std::vector<std::size_t> row(b.size() + 1);
  for (std::size_t j = 0; j <= b.size(); ++j) row[j] = j;
  for (std::size_t i = 1; i <= a.size(); ++i) {
    std::size_t diagonal = row[0];
    row[0] = i;
    for (std::size_t j = 1; j <= b.size(); ++j) {
      const std::size_t above = row[j];
      const bool same = std::tolower(a[i - 1]) == std::tolower(b[j - 1]);
      row[j] = std::min({row[j] + 1, row[j - 1] + 1, diagonal + (same ? 0 : 1)});
      diagonal = above;
    }
  }
  return row[b.size()];
}

TomlSection::TomlSection(std::string file, const toml::table* tbl, std::string path,
                         std::vector<std::string> known_keys, int fallback_line)
    : file_(std::move(file)), tbl_(tbl), path_(std::move(path)), known_(std::move(known_keys)),
      fallback_line_(tbl ? static_cast<int>(tbl->source().begin.line) : fallback_line) {}

const toml::node* TomlSection::node(std::string_view key) const {
  return tbl_ ? tbl_->get(key) : nullptr;
}

bool TomlSection::has(std::string_view key) const { return node(key) != nullptr; }

int TomlSection::line(std::string_view key) const {
  if (const auto* n = node(key)) return static_cast<int>(n->source().begin.line);
  return fallback_line_;
}

std::string TomlSection::key_path(std::string_view key) const {
  return path_.empty() ? std::string(key) : path_ + "." + std::string(key);
}

void TomlSection::fail(std::string_view key, const std::string& what) const {
  throw SceneError(file_, line(key), key_path(key), what);
}

double TomlSection::checked(std::string_view key, double v, Range range) const {
  if (!std::isfinite(v)) fail(key, fmt::format("must be a finite number (got {})", v));
  if (range == Range::positive && !(v > 0)) fail(key, fmt::format("must be positive (got {})", v));
  if (range == Range::non_negative && v < 0)
    fail(key, fmt::format("must not be negative (got {})", v));
  return v;
}

std::optional<double> TomlSection::optional_number(std::string_view key, Range range) const {
  const auto* n = node(key);
  if (!n) return std::nullopt;
  if (auto v = n->value_exact<double>()) return checked(key, *v, range);
  if (auto v = n->value_exact<int64_t>()) return checked(key, static_cast<double>(*v), range);
  fail(key, fmt::format("expected a number, got {}", type_name(*n)));
}

double TomlSection::number(std::string_view key, double fallback, Range range) const {
  return optional_number(key, range).value_or(fallback);
}

std::int64_t TomlSection::checked_integer(std::string_view key, std::int64_t fallback, std::int64_t min_value,
                                          std::int64_t max_value) const {
  const auto* n = node(key);
  if (!n) return fallback;
  auto v = n->value_exact<int64_t>();
  if (!v) fail(key, fmt::format("expected an integer, got {}", type_name(*n)));
  if (*v < min_value) fail(key, fmt::format("must be at least {} (got {})", min_value, *v));
  if (*v > max_value) fail(key, fmt::format("must be at most {} (got {})", max_value, *v));
  return *v;
}

bool TomlSection::boolean(std::string_view key, bool fallback) const {
  const auto* n = node(key);
  if (!n) return fallback;
  auto v = n->value_exact<bool>();
  if (!v) fail(key, "expected true or false");
  return *v;
}

std::string TomlSection::string(std::string_view key, const std::string& fallback) const {
  const auto* n = node(key);
  if (!n) return fallback;
  auto v = n->value_exact<std::string>();
  if (!v) fail(key, "expected a string");
  return *v;
}

std::string TomlSection::choice(std::string_view key, const std::string& fallback,
                                const std::vector<std::string>& allowed) const {
  const std::string v = string(key, fallback);
  if (std::find(allowed.begin(), allowed.end(), v) == allowed.end())
    fail(key, fmt::format("'{}' is not one of: {}", v, fmt::join(allowed, ", ")));
  return v;
}

std::vector<double> TomlSection::number_list(std::string_view key, Range range) const {
  std::vector<double> out;
  const auto* n = node(key);
  if (!n) return out;
  const auto* arr = n->as_array();
  if (!arr) fail(key, "expected an array of numbers");
  for (const auto& e : *arr) {
    if (auto v = e.value_exact<double>()) out.push_back(checked(key, *v, range));
    else if (auto w = e.value_exact<int64_t>()) out.push_back(checked(key, double(*w), range));
    else fail(key, "expected an array of numbers");
  }
  return out;
}

std::vector<std::int64_t> TomlSection::checked_integer_list(std::string_view key, std::int64_t min_value,
                                                           std::int64_t max_value) const {
  std::vector<std::int64_t> out;
  const auto* n = node(key);
  if (!n) return out;
  const auto* arr = n->as_array();
  if (!arr) fail(key, "expected an array of integers");
  for (const auto& e : *arr) {
    auto v = e.value_exact<int64_t>();
    if (!v) fail(key, "expected an array of integers");
    if (*v < min_value) fail(key, fmt::format("entries must be at least {} (got {})", min_value, *v));
    if (*v > max_value) fail(key, fmt::format("entries must be at most {} (got {})", max_value, *v));
    out.push_back(*v);
  }
  return out;
}

const toml::table* TomlSection::table(std::string_view key) const {
  const auto* n = node(key);
  if (!n) return nullptr;
  const auto* t = n->as_table();
  if (!t) fail(key, "expected a table");
  return t;
}

void TomlSection::reject_unknown_keys() const {
  if (!tbl_) return;
  for (auto&& [k, v] : *tbl_) {
    const std::string_view name = k.str();
    if (std::find(known_.begin(), known_.end(), name) != known_.end()) continue;
    std::string best;
    std::size_t best_distance = std::string::npos;
    for (const auto& candidate : known_) {
      const auto dist = edit_distance(name, candidate);
      if (dist < best_distance) best_distance = dist, best = candidate;
    }
    std::string what = "unknown key";
    const bool prefix = !best.empty() && (name.rfind(best, 0) == 0 || best.rfind(name, 0) == 0);
    if (!best.empty() && (prefix || best_distance <= std::max<std::size_t>(2, name.size() / 3)))
      what += fmt::format("; did you mean '{}'?", key_path(best));
    else
      what += fmt::format("; valid keys here: {}", fmt::join(known_, ", "));
    throw SceneError(file_, static_cast<int>(k.source().begin.line), key_path(name), what);
  }
}

}  // namespace cvd::app
