// MPI (through deal.II) must outlive every ElasticBox: one MpiSession for the run.
#include <gtest/gtest.h>

#include "fem/mpi_session.hpp"

int main(int argc, char** argv) {
  ::testing::InitGoogleTest(&argc, argv);
  cvd::fem::MpiSession mpi;
  return RUN_ALL_TESTS();
}
