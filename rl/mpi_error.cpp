// The check of an MPI call's return code (see mpi_error.h).

#include "rl/mpi_error.h"

#include <mpi.h>

#include <stdexcept>
#include <string>

namespace nsr::rl {

void check_mpi(int code, const char* who, const char* call) {
  if (code == MPI_SUCCESS) return;
  char message[MPI_MAX_ERROR_STRING] = {};
  int length = 0;
  if (MPI_Error_string(code, message, &length) != MPI_SUCCESS) length = 0;
  throw std::runtime_error(std::string(who) + ": " + call + " failed (error " +
                           std::to_string(code) + (length > 0 ? ": " : "") +
                           std::string(message, std::size_t(length)) + ")");
}

}  // namespace nsr::rl
