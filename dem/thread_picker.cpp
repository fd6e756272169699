#include "dem/thread_picker.hpp"

#include <algorithm>

namespace cvd::dem {

namespace {
// A measuring slice: about 1.25e5 particle-steps (some 20 ms on one core),
// and at least 32 steps so that one slice's timing is not its start-up.
// Short, because on a loaded machine a slice on the slow count can take
// 20 times as long.
// At most 512 steps: a barrier's cost on a loaded machine is per step, not
// per particle.
std::int64_t probe_length(std::int64_t particles) {
  return std::clamp<std::int64_t>(125000 / std::max<std::int64_t>(1, particles), 32, 512);
}

// Between two measurements of the slower candidate the faster one runs this
// many measuring slices times their speed ratio: the slow slice then costs
// at most 1/64 of the time.
constexpr double exploit_factor = 64;
// Slices shorter than this many steps are not timed (start-up dominates).
constexpr std::int64_t shortest_timed = 16;
}  // namespace

ThreadPicker::ThreadPicker(int most, std::int64_t particles, int first)
    : most_(particles < fewest_to_split ? 1 : std::max(1, most)),
      probe_steps_(probe_length(particles)),
      current_(first == 1 ? 0 : 1) {
  if (most_ == 1) current_ = 0;
}

ThreadPicker::Slice ThreadPicker::next(std::int64_t left) const {
  const int threads = current_ == 0 ? 1 : most_;
  if (most_ == 1) return {1, left};
  const std::int64_t length = probing_ ? probe_steps_ : std::max<std::int64_t>(run_left_, 1);
  return {threads, std::min(left, length)};
}

void ThreadPicker::record(int threads, std::int64_t steps, double seconds) {
  const int k = index(threads);
  steps_[k] += steps;
  if (most_ == 1 || steps < shortest_timed || k != current_) return;
  if (!probing_) {
    // A run slice of the faster candidate also updates its speed.
    seconds_per_step_[k] = seconds / static_cast<double>(steps);
    run_left_ -= steps;
    if (run_left_ <= 0) {
      current_ = 1 - current_;
      probing_ = true;
    }
    return;
  }
  seconds_per_step_[k] = seconds / static_cast<double>(steps);
  const int other = 1 - k;
  if (seconds_per_step_[other] == 0) {  // the other one not measured yet
    current_ = other;
    return;
  }
  // Both measured: run the faster, long enough that the next measurement
  // of the slower costs little.
  const int faster = seconds_per_step_[0] <= seconds_per_step_[1] ? 0 : 1;
  const double ratio = seconds_per_step_[1 - faster] / seconds_per_step_[faster];
  current_ = faster;
  probing_ = false;
  run_left_ = static_cast<std::int64_t>(exploit_factor * ratio * static_cast<double>(probe_steps_));
}

}  // namespace cvd::dem
