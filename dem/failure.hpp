#pragma once
// A numerical failure while running (blow-up, no convergence): the
// application turns it into exit status 1 with its message.
#include <stdexcept>

namespace cvd::dem {

class SimulationFailure : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

}  // namespace cvd::dem
