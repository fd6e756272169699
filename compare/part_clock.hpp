#pragma once
// Wall seconds spent in the named parts of a computation (the comparison's
// reading, references, kernel averaging, profiles, fits, writing). Parts
// nest exclusively: while an inner part runs, the outer one's clock stops,
// so the parts add up to the time spent inside any of them.
#include <chrono>
#include <map>
#include <string>
#include <vector>

namespace cvd::compare {

class PartClock {
 public:
  using clock = std::chrono::steady_clock;

  // Counts from construction to destruction towards `part` (nothing when clock is null).
  class Scope {
   public:
    Scope(PartClock* c, const char* part) : c_(c) {
      if (c_) c_->enter(part);
    }
    ~Scope() {
      if (c_) c_->leave();
    }
    Scope(const Scope&) = delete;
    Scope& operator=(const Scope&) = delete;

   private:
    PartClock* c_;
  };

  const std::map<std::string, double>& seconds() const { return seconds_; }

 private:
  void enter(const char* part) {
    const auto now = clock::now();
    if (!stack_.empty()) seconds_[stack_.back()] += std::chrono::duration<double>(now - since_).count();
    stack_.emplace_back(part);
    since_ = now;
  }
  void leave() {
    const auto now = clock::now();
    seconds_[stack_.back()] += std::chrono::duration<double>(now - since_).count();
    stack_.pop_back();
    since_ = now;
  }
  std::map<std::string, double> seconds_;
  std::vector<std::string> stack_;
  clock::time_point since_;
};

}  // namespace cvd::compare
