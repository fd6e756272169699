#pragma once
// Wall and CPU seconds of the FEM stage's parts (mesh, setup, assemble,
// solve, sampling, averaging, writing ...), in the order they ran. CPU time
// is this process's (all its threads), so on a shared machine it says what a
// part cost even when the wall clock says what else ran.
#include <chrono>
#include <ctime>
#include <string>
#include <utility>
#include <vector>

namespace cvd::fem {

struct PartSeconds {
  double wall = 0, cpu = 0;
  PartSeconds& operator+=(const PartSeconds& o) {
    wall += o.wall;
    cpu += o.cpu;
    return *this;
  }
};

inline double process_cpu_seconds() {
  timespec t{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &t);
  return static_cast<double>(t.tv_sec) + 1e-9 * static_cast<double>(t.tv_nsec);
}

class PartTimer {
 public:
  PartTimer() { restart(); }
  void restart() {
    wall0_ = std::chrono::steady_clock::now();
    cpu0_ = process_cpu_seconds();
  }
  PartSeconds elapsed() const {
    return {std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0_).count(),
            process_cpu_seconds() - cpu0_};
  }

 private:
  std::chrono::steady_clock::time_point wall0_;
  double cpu0_ = 0;
};

// Named parts in the order first added; adding to a name again sums.
struct PartTimes {
  std::vector<std::pair<std::string, PartSeconds>> parts;
  void add(const std::string& name, const PartSeconds& s) {
    for (auto& p : parts)
      if (p.first == name) {
        p.second += s;
        return;
      }
    parts.emplace_back(name, s);
  }
  void add(const PartTimes& other) {
    for (const auto& p : other.parts) add(p.first, p.second);
  }
};

}  // namespace cvd::fem
