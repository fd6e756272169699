#include "app/build_version.hpp"

#include "build_commit.hpp"
#include "build_info.hpp"

namespace cvd::app {

std::string build_version() { return std::string(build::version) + "+" + build::commit; }

}  // namespace cvd::app
