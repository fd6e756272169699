// The fuzz suite's main: `cvd_fuzz_tests --prepare DIR` makes the seed run
// (the ctest fixture fuzz.seed_run); anything else runs the gtest cases
// in a work directory under $TMPDIR, removed when they all pass.
#include <gtest/gtest.h>

#include <cstring>
#include <filesystem>
#include <iostream>

#include "tests/fuzz/fuzz_support.hpp"

int main(int argc, char** argv) {
  if (argc == 3 && std::strcmp(argv[1], "--prepare") == 0) {
    try {
      cvd::fuzz::prepare_seed_run(argv[2]);
    } catch (const std::exception& e) {
      std::cerr << e.what() << "\n";
      return 1;
    }
    std::cout << "fuzz: seed run ready in " << argv[2] << "\n";
    return 0;
  }
  ::testing::InitGoogleTest(&argc, argv);
  const int rc = RUN_ALL_TESTS();
  // The cases of a failing run stay for inspection; a passing run leaves nothing.
  if (rc == 0) std::filesystem::remove_all(cvd::fuzz::work_root());
  return rc;
}
