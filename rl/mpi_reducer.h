#pragma once
// The Reducer of a run over MPI processes (compiled only when CMake finds MPI; NSR_HAVE_MPI is
// then defined for nsr_rl's users): sums are MPI_Allreduce(MPI_IN_PLACE, ..., MPI_SUM) over
// MPI_COMM_WORLD, so every process gets the same sums and the learners stay in lockstep.
// Needs an MpiSession (rl/mpi_session) alive for its whole use.

#include "rl/reducer.h"

namespace nsr::rl {

// Sums over the processes of MPI_COMM_WORLD.
class MpiReducer final : public Reducer {
 public:
  // Takes size and rank from MPI_COMM_WORLD. Throws std::runtime_error when MPI is not
  // initialised (no MpiSession) or a query fails.
  MpiReducer();

  // ------------------------------------------------------------------ Reducer
  int size() const override { return size_; }
  int rank() const override { return rank_; }
  // In-place allreduce sums (in pieces of at most INT_MAX values). Collective: every process
  // must call them in the same order with the same count. Throw std::runtime_error on an MPI
  // error or a negative count.
  void sum(float* values, long count) override;
  void sum(double* values, long count) override;

 private:
  int size_ = 1;  // of MPI_COMM_WORLD
  int rank_ = 0;  // in MPI_COMM_WORLD
};

}  // namespace nsr::rl
