#pragma once
// MPI (and deal.II's one-thread-per-rank policy) for the lifetime of the
// object: create one before any ElasticBox. Works without mpirun (a
// singleton run is one rank).
#include <memory>

namespace cvd::fem {

class MpiSession {
 public:
  MpiSession();
  ~MpiSession();
  MpiSession(const MpiSession&) = delete;
  MpiSession& operator=(const MpiSession&) = delete;
  int rank() const;
  int size() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace cvd::fem
