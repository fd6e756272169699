#pragma once
// Reads one TOML table of a scene with line-accurate errors: typed getters
// with defaults and range checks, and a final check for unknown keys that
// suggests the nearest valid one. Used only by the scene parser.
#include <toml++/toml.h>

#include <cstdint>
#include <limits>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace cvd::app {

enum class Range { any, positive, non_negative };

// T as written, never deduced from an argument: integer<int>(...) is int
// only when asked for, never because a default happened to be a small literal.
template <class T>
struct Exactly {
  using type = T;
};

class TomlSection {
 public:
  // tbl may be null (the table is absent: every getter returns its default).
  TomlSection(std::string file, const toml::table* tbl, std::string path,
              std::vector<std::string> known_keys, int fallback_line = 0);

  bool has(std::string_view key) const;
  double number(std::string_view key, double fallback, Range range = Range::any) const;
  std::optional<double> optional_number(std::string_view key, Range range = Range::any) const;
  // An integer key read as T: checked in 64 bits against min_value and
  // max_value (by default T's largest value) before it is narrowed, so no
  // value is ever cut to fit.
  template <class T = std::int64_t>
  T integer(std::string_view key, typename Exactly<T>::type fallback, std::int64_t min_value,
            std::int64_t max_value = static_cast<std::int64_t>(std::numeric_limits<T>::max())) const {
    return static_cast<T>(checked_integer(key, fallback, min_value, max_value));
  }
  bool boolean(std::string_view key, bool fallback) const;
  std::string choice(std::string_view key, const std::string& fallback,
                     const std::vector<std::string>& allowed) const;
  std::string string(std::string_view key, const std::string& fallback) const;
  std::vector<double> number_list(std::string_view key, Range range) const;
  template <class T = std::int64_t>
  std::vector<T> integer_list(std::string_view key, std::int64_t min_value) const {
    std::vector<T> out;
    for (std::int64_t v : checked_integer_list(key, min_value, std::numeric_limits<T>::max()))
      out.push_back(static_cast<T>(v));
    return out;
  }
  const toml::table* table(std::string_view key) const;  // null when absent

  // Line of a key (or of the table when the key is absent).
  int line(std::string_view key) const;
  std::string key_path(std::string_view key) const;
  [[noreturn]] void fail(std::string_view key, const std::string& what) const;
  // Throws on the first key that is not in known_keys.
  void reject_unknown_keys() const;

  const std::string& file() const { return file_; }

 private:
  const toml::node* node(std::string_view key) const;
  double checked(std::string_view key, double v, Range range) const;
  std::int64_t checked_integer(std::string_view key, std::int64_t fallback, std::int64_t min_value,
                               std::int64_t max_value) const;
  std::vector<std::int64_t> checked_integer_list(std::string_view key, std::int64_t min_value,
                                                 std::int64_t max_value) const;
  std::string file_;
  const toml::table* tbl_;
  std::string path_;
  std::vector<std::string> known_;
  int fallback_line_;
};

// Edit distance, for "did you mean" suggestions.
std::size_t edit_distance(std::string_view a, std::string_view b);

}  // namespace cvd::app
