// The MPI half of tests/rl/mpi_equivalence_test: `mpirun -np N mpi_equivalence_main OUT` runs
// the run of mpi_equivalence_run.h with one worker per process under MpiReducer (worker g of
// the run on rank g), and every rank writes its record: rank 0 to OUT, rank r > 0 to
// OUT.rank<r> (the test checks that all ranks hold the same parameters). First it checks the
// reducer's sums on values that differ per rank. Prints nothing unless it fails; then it reports
// on stderr and aborts the job (exit status 1; 2 for a bad usage).

#include <mpi.h>

#include <exception>
#include <iostream>
#include <stdexcept>
#include <string>
#include <vector>

#include "rl/mpi_reducer.h"
#include "rl/mpi_session.h"
#include "tests/rl/mpi_equivalence_run.h"

namespace {

// Throws std::runtime_error unless MpiReducer sums floats and doubles over the ranks exactly:
// rank r contributes r + 1 + i / 4 (exact in float) at position i, so the sums are known.
void check_reducer(nsr::rl::MpiReducer& reducer) {
  const int n = reducer.size(), r = reducer.rank();
  std::vector<float> floats(1000);
  std::vector<double> doubles(3);
  for (std::size_t i = 0; i < floats.size(); ++i) floats[i] = float(r + 1) + float(i) / 4.0f;
  for (std::size_t i = 0; i < doubles.size(); ++i) doubles[i] = double(r + 1) + double(i) / 4.0;
  reducer.sum(floats.data(), long(floats.size()));
  reducer.sum(doubles.data(), long(doubles.size()));
  reducer.sum(doubles.data(), 0);  // nothing to sum: a no-op
  const double rank_sum = n * (n + 1) / 2.0;
  for (std::size_t i = 0; i < floats.size(); ++i)
    if (double(floats[i]) != rank_sum + n * double(i) / 4.0)
      throw std::runtime_error("MpiReducer: wrong float sum at " + std::to_string(i));
  for (std::size_t i = 0; i < doubles.size(); ++i)
    if (doubles[i] != rank_sum + n * double(i) / 4.0)
      throw std::runtime_error("MpiReducer: wrong double sum at " + std::to_string(i));
}

}  // namespace

int main(int argc, char** argv) {
  using namespace nsr::rl;
  try {
    MpiSession session(&argc, &argv);
    try {
      if (argc != 2) {
        if (session.rank() == 0) std::cerr << "usage: mpi_equivalence_main OUT\n";
        return 2;
      }
      MpiReducer reducer;
      if (reducer.size() != session.size() || reducer.rank() != session.rank())
        throw std::runtime_error("MpiReducer and MpiSession disagree on size or rank");
      check_reducer(reducer);
      const std::vector<float> record = mpi_equivalence::run(1, &reducer);
      mpi_equivalence::write_record(mpi_equivalence::rank_path(argv[1], session.rank()), record);
    } catch (const std::exception& error) {
      // The other ranks may wait in a collective: end the whole job.
      std::cerr << "mpi_equivalence_main (rank " << session.rank() << "): " << error.what() << "\n";
      MPI_Abort(MPI_COMM_WORLD, 1);
      return 1;
    }
  } catch (const std::exception& error) {
    std::cerr << "mpi_equivalence_main: " << error.what() << "\n";
    return 1;
  }
  return 0;
}
