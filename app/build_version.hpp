#pragma once
// The version a run records and a study's resume compares: the project
// version and the commit of the source tree it was built from.
#include <string>

namespace cvd::app {

// "0.1.0+<git describe --dirty>", or "0.1.0+unknown" outside a git checkout.
std::string build_version();

}  // namespace cvd::app
