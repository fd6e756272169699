#pragma once
// The one way the command line gives the user a warning: "warning: TEXT" on
// stderr. Modules print nothing; they return their warnings (the scene
// parser's, the FEM stage's) and the command that called them gives them here.
#include <iostream>
#include <string>
#include <vector>

namespace cvd::app {

inline void print_warning(const std::string& text) { std::cerr << "warning: " << text << "\n"; }

inline void print_warnings(const std::vector<std::string>& texts) {
  for (const std::string& w : texts) print_warning(w);
}

}  // namespace cvd::app
