#include "rl/mpi_session.h"

#include <mpi.h>

#include <stdexcept>
#include <string>

#include "rl/mpi_error.h"

namespace nsr::rl {

namespace {

// MPI's error check, as this class's.
void check(int code, const char* call) { check_mpi(code, "MpiSession", call); }

}  // namespace

// ---------------------------------------------------------------------------------------------
// Lifetime
// ---------------------------------------------------------------------------------------------

MpiSession::MpiSession(int* argc, char*** argv) {
  int initialized = 0, finalized = 0;
  check(MPI_Initialized(&initialized), "MPI_Initialized");
  check(MPI_Finalized(&finalized), "MPI_Finalized");
  if (initialized || finalized)
    throw std::runtime_error(
        "MpiSession: MPI is already initialised in this process (one session per process)");
  check(MPI_Init(argc, argv), "MPI_Init");
  try {
    // Errors on the world communicator come back as codes (then exceptions), not as an abort.
    check(MPI_Comm_set_errhandler(MPI_COMM_WORLD, MPI_ERRORS_RETURN), "MPI_Comm_set_errhandler");
    check(MPI_Comm_size(MPI_COMM_WORLD, &size_), "MPI_Comm_size");
    check(MPI_Comm_rank(MPI_COMM_WORLD, &rank_), "MPI_Comm_rank");
  } catch (...) {
    MPI_Finalize();
    throw;
  }
}

MpiSession::~MpiSession() { MPI_Finalize(); }

}  // namespace nsr::rl
