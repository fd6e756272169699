// Where a CG grid lies in the box (fem/kernel_averaging.hpp, placement_of):
// the kernel average's offset planes follow from it.
#include <gtest/gtest.h>

#include "fem/kernel_averaging.hpp"

namespace cvd::fem {
namespace {

TEST(KernelAveraging, PlacementOfTheCgGrids) {
  const BoxSize box{10, 8, 5};
  EXPECT_EQ(placement_of({{-5, -4, 0}, {0.1, 0, 0}, {0, 0.1, 0}, 101, 81}, box), GridPlacement::horizontal);
  EXPECT_EQ(placement_of({{-5, -4, 0}, {0, 0.1, 0}, {0, 0, 0.1}, 81, 51}, box), GridPlacement::side_wall);
  EXPECT_EQ(placement_of({{-5, 4, 0}, {0.1, 0, 0}, {0, 0, 0.1}, 101, 51}, box), GridPlacement::side_wall);
  // The central slice y = 0 is vertical but inside the box.
  EXPECT_EQ(placement_of({{-5, 0, 0}, {0.1, 0, 0}, {0, 0, 0.1}, 101, 51}, box), GridPlacement::other);
}

}  // namespace
}  // namespace cvd::fem
