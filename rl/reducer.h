#pragma once
// Where the workers' numbers meet: gradients are summed and normaliser statistics averaged over
// all processes. In one process (any number of in-process workers) the reduction is the
// identity; across MPI processes it is MPI_Allreduce (rl/mpi_reducer).

namespace nsr::rl {

// Sums values over the processes of a run, in place.
class Reducer {
 public:
  virtual ~Reducer() = default;
  // Processes taking part, and this one's index in [0, size()).
  virtual int size() const = 0;
  virtual int rank() const = 0;
  // values <- sum over processes of values (every process gets the same sums).
  virtual void sum(float* values, long count) = 0;
  virtual void sum(double* values, long count) = 0;
};

// A run in one process: sums over one process are the values themselves.
class LocalReducer final : public Reducer {
 public:
  int size() const override { return 1; }
  int rank() const override { return 0; }
  void sum(float*, long) override {}
  void sum(double*, long) override {}
};

}  // namespace nsr::rl
