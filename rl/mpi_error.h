#pragma once
// The one check of an MPI call's return code, for rl/mpi_session and rl/mpi_reducer (built only
// with MPI; MPI_COMM_WORLD returns its errors to them: MPI_ERRORS_RETURN).

namespace nsr::rl {

// Throws std::runtime_error "<who>: <call> failed (error <code>: <MPI's message>)" unless `code`
// is MPI_SUCCESS.
void check_mpi(int code, const char* who, const char* call);

}  // namespace nsr::rl
