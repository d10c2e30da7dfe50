// Tests of rl/mpi_reducer and rl/mpi_session through a whole run: the same training (the run of
// mpi_equivalence_run.h: PointGoalEnv, NSR weighting, 2 cycles x 10 updates) once with 2 workers
// in one process and once as 2 MPI processes of 1 worker each (`mpirun -np 2 --oversubscribe
// rl_mpi_equivalence_main`) must give the same parameters and normaliser statistics up to float
// summation order, both ranks the same bits, and the same evaluations; a run with 1 worker must
// differ (so the comparison can fail). Also: the Trainer prints nothing.
// Built only when nsr_rl has MPI (NSR_HAVE_MPI); fails, rather than passes, without mpirun.

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "tests/rl/mpi_equivalence_run.h"

namespace nsr::rl {
namespace {

namespace me = mpi_equivalence;

// Relative tolerance of the cross-process comparison with one thread, on
// |a - b| / max(|a|, |b|, 1): the in-process run then sums both workers' samples in one matrix
// product, the processes each sum their own and then add, so the parameters differ by rounding
// that Adam carries through the 20 steps (seen: 6e-8).
constexpr float kTolerance = 1e-5f;

// ---------------------------------------------------------------------------------------------
// Helpers
// ---------------------------------------------------------------------------------------------

// The largest differences between two records of equal length.
struct Difference {
  float max_absolute = 0.0f;  // max |a - b|
  float max_relative = 0.0f;  // max |a - b| / max(|a|, |b|, 1)
  std::size_t index = 0;      // where max_relative is
};

// Compares two records of equal length.
Difference compare(const std::vector<float>& a, const std::vector<float>& b) {
  Difference d;
  for (std::size_t i = 0; i < std::min(a.size(), b.size()); ++i) {
    const float absolute = std::abs(a[i] - b[i]);
    const float relative = absolute / std::max({std::abs(a[i]), std::abs(b[i]), 1.0f});
    d.max_absolute = std::max(d.max_absolute, absolute);
    if (relative > d.max_relative) {
      d.max_relative = relative;
      d.index = i;
    }
  }
  return d;
}

// The record's sections (see mpi_equivalence_run.h), from a trainer of the run.
struct Layout {
  std::size_t initial = 0;    // initial actor and critic parameters, first
  std::size_t successes = 0;  // evaluation success rates, last
};
// The layout of this run's records.
Layout layout() {
  Trainer trainer(me::settings(1), me::make_env);
  Layout l;
  l.initial = std::size_t(trainer.learner().actor().parameter_count() +
                          trainer.learner().critic().parameter_count());
  l.successes = std::size_t(trainer.settings().epochs * trainer.settings().cycles_per_epoch);
  return l;
}

// `values` without its first `head` and last `tail` entries.
std::vector<float> middle(const std::vector<float>& values, std::size_t head, std::size_t tail) {
  return std::vector<float>(values.begin() + std::ptrdiff_t(head),
                            values.end() - std::ptrdiff_t(tail));
}

// The contents of a text file ("" when missing).
std::string read_text(const std::string& path) {
  std::ifstream in(path);
  std::stringstream text;
  text << in.rdbuf();
  return text.str();
}

// Runs the MPI program on `processes` processes; fills `records` with the records of the ranks
// (rank order) and `log` with mpirun's output. Returns mpirun's exit status (-1 when mpirun is
// missing).
int run_mpi(int processes, std::vector<std::vector<float>>& records, std::string& log) {
  const std::filesystem::path folder = std::filesystem::temp_directory_path() /
                                       ("nsr_mpi_equivalence_" + std::to_string(long(::getpid())));
  std::filesystem::create_directories(folder);
  const std::string out = (folder / "record.bin").string();
  const std::string log_path = (folder / "mpirun.log").string();
  if (std::system(("command -v '" + std::string(NSR_MPIRUN) + "' >/dev/null 2>&1").c_str()) != 0)
    return -1;
  // CI containers run as root, which Open MPI refuses without these; shared memory without the
  // single-copy (CMA/ptrace) path, which containers often forbid; no network transports.
  ::setenv("OMPI_ALLOW_RUN_AS_ROOT", "1", 1);
  ::setenv("OMPI_ALLOW_RUN_AS_ROOT_CONFIRM", "1", 1);
  ::setenv("OMPI_MCA_btl_vader_single_copy_mechanism", "none", 1);
#if defined(__SANITIZE_ADDRESS__)
  // Under ASan the ranks record whole allocation stacks (the slow unwinder): Debian's OpenMPI is
  // built without frame pointers, so the fast one stops in it at the first frame, in components
  // unloaded before the leak report, and only whole stacks reach the libmpi and libopen-pal
  // frames that scripts/sanitizers/lsan.supp names.
  const char* asan_options = std::getenv("ASAN_OPTIONS");
  const std::string rank_options =
      std::string(asan_options != nullptr ? asan_options : "") + ":fast_unwind_on_malloc=0";
  ::setenv("ASAN_OPTIONS", rank_options.c_str(), 1);
#endif
  const std::string command = "'" + std::string(NSR_MPIRUN) + "' -np " + std::to_string(processes) +
                              " --oversubscribe --bind-to none --mca pml ob1 --mca btl self,vader"
                              " --timeout 120 '" NSR_MPI_EQUIVALENCE_PROGRAM "' '" +
                              out + "' >'" + log_path + "' 2>&1";
  const int status = std::system(command.c_str());
  log = read_text(log_path);
  records.clear();
  if (status == 0)
    for (int rank = 0; rank < processes; ++rank)
      records.push_back(me::read_record(me::rank_path(out, rank)));
  std::filesystem::remove_all(folder);
  return status;
}

// ---------------------------------------------------------------------------------------------
// Tests
// ---------------------------------------------------------------------------------------------

TEST(MpiEquivalenceTest, TrainerPrintsNothing) {
  testing::internal::CaptureStdout();
  testing::internal::CaptureStderr();
  std::vector<float> record;
  std::string error;
  try {
    record = me::run(2, nullptr);
  } catch (const std::exception& e) {
    error = e.what();  // reported once the streams are back
  }
  const std::string out = testing::internal::GetCapturedStdout();
  const std::string err = testing::internal::GetCapturedStderr();
  ASSERT_EQ(error, "") << "the run threw";
  EXPECT_EQ(out, "");
  EXPECT_EQ(err, "");
  EXPECT_FALSE(record.empty());
}

TEST(MpiEquivalenceTest, TwoProcessesMatchTwoInProcessWorkers) {
  const Layout l = layout();
  const std::vector<float> local = me::run(2, nullptr);
  const std::vector<float> local_threads = me::run(2, nullptr, 2);
  const std::vector<float> single = me::run(1, nullptr);
  ASSERT_EQ(local.size(), single.size());

  std::vector<std::vector<float>> ranks;
  std::string log;
  const int status = run_mpi(2, ranks, log);
  ASSERT_NE(status, -1) << "mpirun (" << NSR_MPIRUN
                        << ") is not available: install openmpi-bin to run this test";
  ASSERT_EQ(status, 0) << "mpirun failed (status " << status << "); its output:\n" << log;
  EXPECT_EQ(log, "") << "the MPI program should print nothing";
  ASSERT_EQ(ranks.size(), 2u);
  ASSERT_EQ(ranks[0].size(), local.size());

  // Both ranks hold the same bits: initial parameters (from settings.seed only), the parameters
  // after the same summed updates, the normalisers and the evaluations (counts summed).
  EXPECT_TRUE(ranks[0] == ranks[1])
      << "the ranks differ: " << compare(ranks[0], ranks[1]).max_absolute;
  // The same initial networks as in one process, bit for bit.
  EXPECT_TRUE(
      std::equal(local.begin(), local.begin() + std::ptrdiff_t(l.initial), ranks[0].begin()));
  // The same evaluations.
  const std::vector<float> successes(ranks[0].end() - std::ptrdiff_t(l.successes), ranks[0].end());
  std::printf("evaluation success rates after the cycles:");
  for (float success : successes) std::printf(" %.2f", double(success));
  std::printf("\n");
  EXPECT_THAT(successes,
              testing::ElementsAreArray(local.end() - std::ptrdiff_t(l.successes), local.end()));

  // The trained parameters and statistics, up to summation order.
  const std::vector<float> mpi_trained = middle(ranks[0], l.initial, l.successes);
  const Difference d = compare(middle(local, l.initial, l.successes), mpi_trained);
  const Difference dt = compare(middle(local_threads, l.initial, l.successes), mpi_trained);
  const Difference d1 = compare(middle(single, l.initial, l.successes), mpi_trained);
  std::printf("2 processes vs 2 workers (1 thread):  max |diff| %.3g, max relative %.3g\n",
              double(d.max_absolute), double(d.max_relative));
  std::printf("2 processes vs 2 workers (2 threads): max |diff| %.3g, max relative %.3g\n",
              double(dt.max_absolute), double(dt.max_relative));
  std::printf("2 processes vs 1 worker:              max |diff| %.3g, max relative %.3g\n",
              double(d1.max_absolute), double(d1.max_relative));
  EXPECT_LE(d.max_relative, kTolerance) << "at record index " << d.index;
  // With 2 threads each thread's share of an update is one worker's batch, and the learner adds
  // the two shares' gradients: the same additions as the allreduce of 2 ranks, so the same bits
  // (the normalisers' double sums differ in order, but not after rounding to float here).
  EXPECT_EQ(dt.max_absolute, 0.0f) << "at record index " << dt.index;
  // A different run is far outside the tolerance.
  EXPECT_GT(d1.max_relative, 100 * kTolerance);
}

}  // namespace
}  // namespace nsr::rl
