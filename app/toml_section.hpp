#pragma once
// Reads one TOML table of a scene with line-accurate errors: typed getters
// with defaults and range checks, and a final check for unknown keys that
// suggests the nearest valid one. Used only by the scene parser.
#include <toml++/toml.h>

#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace cvd::app {

enum class Range { any, positive, non_negative };

class TomlSection {
 public:
  // tbl may be null (the table is absent: every getter returns its default).
  TomlSection(std::string file, const toml::table* tbl, std::string path,
              std::vector<std::string> known_keys, int fallback_line = 0);

  bool has(std::string_view key) const;
  double number(std::string_view key, double fallback, Range range = Range::any) const;
  std::optional<double> optional_number(std::string_view key, Range range = Range::any) const;
  long integer(std::string_view key, long fallback, long min_value) const;
  bool boolean(std::string_view key, bool fallback) const;
  std::string choice(std::string_view key, const std::string& fallback,
                     const std::vector<std::string>& allowed) const;
  std::string string(std::string_view key, const std::string& fallback) const;
  std::vector<double> number_list(std::string_view key, Range range) const;
  std::vector<long> integer_list(std::string_view key, long min_value) const;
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
  std::string file_;
  const toml::table* tbl_;
  std::string path_;
  std::vector<std::string> known_;
  int fallback_line_;
};

// Edit distance, for "did you mean" suggestions.
std::size_t edit_distance(std::string_view a, std::string_view b);

}  // namespace cvd::app
