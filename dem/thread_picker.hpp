#pragma once
// The engine's thread count, chosen by measured speed. Two barriers per
// step pay off when every thread has a core to itself and the step is not
// too short, and cost far more than they save when another process holds a
// core (a barrier then waits for a descheduled thread: measured 17x slower
// on 2 threads than on 1 for the 1372-particle demo box on a loaded 2-core
// machine, and faster on a quiet one). Since the engine's result is the
// same bit for bit for every thread count, the count may change between
// any two steps: the picker times slices of steps on 1 and on `most`
// threads, runs the faster one, and re-measures the other now and then
// (rarely enough that its cost stays a few per cent when it is the slow
// one), so it follows the machine's load. Boxes under 500 particles stay on
// one thread.
#include <cstdint>

namespace cvd::dem {

class ThreadPicker {
 public:
  // Below this many particles a step is too short to split at all (a few
  // microseconds of work against two barriers): one thread, nothing
  // measured, and the engine's other loops on one thread too (an idle
  // OpenMP thread spinning at a barrier slows a second process sharing
  // the cores many times over).
  static constexpr std::int64_t fewest_to_split = 500;

  // Chooses between 1 and `most` threads for `particles` particles; `first`
  // is the count tried first (the one expected to be faster).
  ThreadPicker(int most, std::int64_t particles, int first);

  struct Slice {
    int threads;
    std::int64_t steps;
  };
  // The thread count and length (at most `left` steps) of the next slice.
  Slice next(std::int64_t left) const;
  // A slice of `steps` steps on `threads` threads took `seconds`.
  void record(int threads, std::int64_t steps, double seconds);
  // Steps run so far on 1 thread and on `most` threads.
  std::int64_t steps_on(int threads) const { return steps_[index(threads)]; }
  int most() const { return most_; }

 private:
  int most_;
  std::int64_t probe_steps_;  // length of a measuring slice
  double seconds_per_step_[2] = {0, 0};  // last measured, per candidate (0: not yet)
  std::int64_t steps_[2] = {0, 0};
  int current_;                 // candidate index being run: 0 (1 thread) or 1 (most)
  std::int64_t run_left_ = 0;   // steps left before the other candidate is re-measured
  bool probing_ = true;         // the current slice measures a candidate
  int index(int threads) const { return threads == 1 ? 0 : 1; }
};

}  // namespace cvd::dem
