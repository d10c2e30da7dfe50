#include "rl/mpi_reducer.h"

#include <mpi.h>

#include <algorithm>
#include <climits>
#include <stdexcept>
#include <string>

#include "rl/mpi_error.h"

namespace nsr::rl {

namespace {

// MPI's error check, as this class's.
void check(int code, const char* call) { check_mpi(code, "MpiReducer", call); }

// The in-place SUM allreduce of `count` values of `type`, in pieces MPI's int counts can hold.
template <typename T>
void allreduce_sum(T* values, long count, MPI_Datatype type) {
  if (count < 0)
    throw std::runtime_error("MpiReducer::sum: negative count " + std::to_string(count));
  for (long done = 0; done < count;) {
    const int piece = int(std::min<long>(count - done, INT_MAX));
    check(MPI_Allreduce(MPI_IN_PLACE, values + done, piece, type, MPI_SUM, MPI_COMM_WORLD),
          "MPI_Allreduce");
    done += piece;
  }
}

}  // namespace

// ---------------------------------------------------------------------------------------------
// Construction
// ---------------------------------------------------------------------------------------------

MpiReducer::MpiReducer() {
  int initialized = 0, finalized = 0;
  check(MPI_Initialized(&initialized), "MPI_Initialized");
  check(MPI_Finalized(&finalized), "MPI_Finalized");
  if (!initialized || finalized)
    throw std::runtime_error("MpiReducer: MPI is not initialised (make an MpiSession first)");
  check(MPI_Comm_size(MPI_COMM_WORLD, &size_), "MPI_Comm_size");
  check(MPI_Comm_rank(MPI_COMM_WORLD, &rank_), "MPI_Comm_rank");
}

// ---------------------------------------------------------------------------------------------
// Sums
// ---------------------------------------------------------------------------------------------

void MpiReducer::sum(float* values, long count) { allreduce_sum(values, count, MPI_FLOAT); }

void MpiReducer::sum(double* values, long count) { allreduce_sum(values, count, MPI_DOUBLE); }

}  // namespace nsr::rl
