#pragma once
// Error kinds that decide the exit status of `cvd` (docs/design.md): 2 for bad
// input, 1 for a failure while running.
#include <stdexcept>
#include <string>

namespace cvd::app {

// Bad scene input: names the file, the line (0 when none applies) and the key.
class SceneError : public std::runtime_error {
 public:
  SceneError(std::string file, int line, std::string key, const std::string& what)
      : std::runtime_error(format(file, line, key, what)),
        file_(std::move(file)), line_(line), key_(std::move(key)) {}
  const std::string& file() const { return file_; }
  int line() const { return line_; }
  const std::string& key() const { return key_; }

 private:
  static std::string format(const std::string& file, int line, const std::string& key,
                            const std::string& what) {
    std::string s = file;
    if (line > 0) s += ":" + std::to_string(line);
    s += ": ";
    if (!key.empty()) s += "key '" + key + "': ";
    return s + what;
  }
  std::string file_;
  int line_;
  std::string key_;
};

// Other bad input (command-line arguments, missing or corrupt run-directory files).
class UsageError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// A numerical or runtime failure (unstable step, solver not converging).
class RunFailure : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

}  // namespace cvd::app
