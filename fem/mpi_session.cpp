#include "fem/mpi_session.hpp"

#include <deal.II/base/mpi.h>

namespace cvd::fem {

struct MpiSession::Impl {
  // MPI_Init wants argc/argv; the command line is parsed elsewhere.
  int argc = 1;
  char name[4] = "cvd";
  char* args[2] = {name, nullptr};
  char** argv = args;
  dealii::Utilities::MPI::MPI_InitFinalize mpi{argc, argv, 1};
};

MpiSession::MpiSession() : impl_(std::make_unique<Impl>()) {}
MpiSession::~MpiSession() = default;
int MpiSession::rank() const {
  return static_cast<int>(dealii::Utilities::MPI::this_mpi_process(MPI_COMM_WORLD));
}
int MpiSession::size() const {
  return static_cast<int>(dealii::Utilities::MPI::n_mpi_processes(MPI_COMM_WORLD));
}

}  // namespace cvd::fem
