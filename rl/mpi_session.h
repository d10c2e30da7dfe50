#pragma once
// The MPI environment of one process (compiled only when CMake finds MPI; NSR_HAVE_MPI is then
// defined for nsr_rl's users). One MpiSession per process, made before anything else uses MPI
// and destroyed after: it calls MPI_Init and MPI_Finalize, and makes MPI_COMM_WORLD return error
// codes (turned into exceptions by rl/mpi_reducer) instead of aborting the job. A program started
// without mpirun runs as one process of size 1.

namespace nsr::rl {

// MPI_Init for the lifetime of the object.
class MpiSession {
 public:
  // Initialises MPI (argc and argv may be null). Throws std::runtime_error when MPI is or was
  // already initialised in this process, or when MPI_Init fails.
  MpiSession(int* argc = nullptr, char*** argv = nullptr);
  // Finalises MPI; errors are ignored (a destructor cannot report them).
  ~MpiSession();
  MpiSession(const MpiSession&) = delete;
  MpiSession& operator=(const MpiSession&) = delete;

  // Processes in MPI_COMM_WORLD, and this one's rank in [0, size()).
  int size() const { return size_; }
  int rank() const { return rank_; }
  // Whether this process is one of several (started by mpirun with -np > 1).
  bool distributed() const { return size_ > 1; }

 private:
  int size_ = 1;  // of MPI_COMM_WORLD
  int rank_ = 0;  // in MPI_COMM_WORLD
};

}  // namespace nsr::rl
