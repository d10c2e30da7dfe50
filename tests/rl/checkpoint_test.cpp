// Tests of rl/checkpoint on small runs of the point task (no physics): a resumed run continues
// bit-identically (2 epochs straight equal 1 epoch, checkpoint, a fresh trainer, resume, 1
// epoch), with one worker and with two workers on two threads; a checkpoint without buffers
// loads and training goes on; every kind of bad file (missing, bad magic, other version,
// truncated, corrupted, trailing bytes, another run's, a record the trainer rejects) gives a
// std::runtime_error naming the file and leaves the trainer unchanged; and the write is
// atomic: no temporary file is left, and a failed write loses nothing already written.

#include "rl/checkpoint.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/resource.h>
#include <unistd.h>

#include <cmath>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <iterator>
#include <memory>
#include <sstream>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "rl/point_goal_env.h"
#include "rl/random.h"
#include "rl/sample_weighting.h"
#include "rl/tensor.h"
#include "rl/trainer.h"
#include "rl/trainer_settings.h"

namespace nsr::rl {
namespace {

using ::testing::HasSubstr;
namespace fs = std::filesystem;

// ---------------------------------------------------------------------------------------------
// Helpers: small runs, the state of a trainer, files
// ---------------------------------------------------------------------------------------------

// A small, fast run of the point task: 2 epochs x 3 cycles x 10 updates of batch 32, networks
// of 32 units, a buffer of 40 episodes, 2 evaluation episodes per worker every cycle.
TrainerSettings small_settings(WeightingMode mode = WeightingMode::kNsr, int workers = 1,
                               int threads = 1) {
  TrainerSettings settings;
  settings.workers = workers;
  settings.threads = threads;
  settings.rollouts_per_worker = 1;
  settings.epochs = 2;
  settings.cycles_per_epoch = 3;
  settings.updates_per_cycle = 10;
  settings.batch_size = 32;
  settings.buffer_transitions = 40 * 50;
  settings.evaluation_episodes_per_worker = 2;
  settings.evaluate_every_cycle_epochs = 2;
  settings.weighting = mode;
  settings.ddpg.hidden_size = 32;
  settings.rnd.hidden_size = 32;
  settings.seed = 11;
  return settings;
}

// Point tasks, one per worker, each first seeded from its worker index (the trainer reseeds
// them every cycle anyway).
EnvFactory point_envs(PointGoalEnvConfig config = {}) {
  return [config](int global_index) {
    return std::make_unique<PointGoalEnv>(config, std::uint64_t(500 + global_index));
  };
}

// The bytes of a vector (so that comparisons are bit for bit, -0 and NaN included).
template <typename Derived>
std::string raw_bytes(const Eigen::DenseBase<Derived>& values) {
  const auto& evaluated = values.derived().eval();
  return std::string(reinterpret_cast<const char*>(evaluated.data()),
                     std::size_t(evaluated.size()) * sizeof(typename Derived::Scalar));
}

// Every piece of a trainer's learning state, as named bytes: the four networks, both Adams,
// the normalisers, the counters, and per worker the random stream, the RND and the buffer.
struct TrainerState {
  std::vector<std::pair<std::string, std::string>> fields;  // name, bytes

  // Adds one field.
  void add(const std::string& name, std::string bytes) {
    fields.emplace_back(name, std::move(bytes));
  }
};

// The state of `trainer` now.
TrainerState capture(Trainer& trainer) {
  TrainerState state;
  const DdpgLearner& learner = trainer.learner();
  state.add("actor", raw_bytes(learner.actor().parameters()));
  state.add("critic", raw_bytes(learner.critic().parameters()));
  state.add("target actor", raw_bytes(learner.target_actor().parameters()));
  state.add("target critic", raw_bytes(learner.target_critic().parameters()));
  for (const auto& [name, adam] : {std::pair{"actor adam", &learner.actor_optimizer()},
                                   std::pair{"critic adam", &learner.critic_optimizer()}}) {
    state.add(std::string(name) + " m", raw_bytes(adam->first_moment()));
    state.add(std::string(name) + " v", raw_bytes(adam->second_moment()));
    state.add(std::string(name) + " steps", std::to_string(adam->step_count()));
  }
  for (const auto& [name, normalizer] :
       {std::pair{"observation normaliser", &trainer.observation_normalizer()},
        std::pair{"goal normaliser", &trainer.goal_normalizer()}}) {
    state.add(std::string(name) + " mean", raw_bytes(normalizer->mean()));
    state.add(std::string(name) + " std", raw_bytes(normalizer->std()));
    state.add(std::string(name) + " sum", raw_bytes(normalizer->total_sum()));
    state.add(std::string(name) + " sumsq", raw_bytes(normalizer->total_sumsq()));
    state.add(std::string(name) + " count", std::to_string(normalizer->total_count()));
  }
  state.add("cycles done", std::to_string(trainer.cycles_done()));
  for (int k = 0; k < trainer.worker_count(); ++k) {
    TrainingWorker& worker = trainer.worker(k);
    const std::string prefix = "worker " + std::to_string(k) + " ";
    state.add(prefix + "random", worker.random().save());
    state.add(prefix + "rnd predictor", raw_bytes(worker.rnd().predictor().parameters()));
    state.add(prefix + "rnd target", raw_bytes(worker.rnd().target().parameters()));
    state.add(prefix + "rnd adam m", raw_bytes(worker.rnd().optimizer().first_moment()));
    state.add(prefix + "rnd adam v", raw_bytes(worker.rnd().optimizer().second_moment()));
    const EpisodeBuffer& buffer = worker.buffer();
    state.add(prefix + "buffer episodes", std::to_string(buffer.size_episodes()));
    state.add(prefix + "buffer stores", std::to_string(buffer.stores_total()));
    std::string episodes;
    for (int e = 0; e < buffer.size_episodes(); ++e)
      episodes += raw_bytes(buffer.observations(e)) + raw_bytes(buffer.achieved_goals(e)) +
                  raw_bytes(buffer.desired_goal(e)) + raw_bytes(buffer.actions(e));
    state.add(prefix + "buffer data", std::move(episodes));
  }
  return state;
}

// Expects two states to be bit-identical, naming every field that differs.
void expect_identical(const TrainerState& expected, const TrainerState& actual) {
  ASSERT_EQ(expected.fields.size(), actual.fields.size());
  for (std::size_t i = 0; i < expected.fields.size(); ++i) {
    EXPECT_EQ(expected.fields[i].first, actual.fields[i].first);
    EXPECT_TRUE(expected.fields[i].second == actual.fields[i].second)
        << expected.fields[i].first << " differs";
  }
}

// What a cycle reports that must repeat exactly (the timings excepted).
std::vector<double> deterministic_part(const CycleReport& report) {
  return {double(report.epoch),    double(report.cycle),   double(report.env_steps),
          double(report.episodes), double(report.updates), double(report.evaluated),
          report.success_rate,     report.actor_loss,      report.critic_loss,
          report.rnd_loss,         report.weight_mean,     report.weight_max};
}

// Runs `cycles` cycles; returns their reports' deterministic parts.
std::vector<std::vector<double>> run_cycles(Trainer& trainer, int cycles) {
  std::vector<std::vector<double>> reports;
  for (int c = 0; c < cycles; ++c) reports.push_back(deterministic_part(trainer.run_cycle()));
  return reports;
}

// A file's bytes.
std::string read_bytes(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
}

// Writes `bytes` as the file `path`.
void write_bytes(const std::string& path, const std::string& bytes) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out.write(bytes.data(), std::streamsize(bytes.size()));
}

// `value` as `bytes` little-endian bytes.
std::string little_endian(std::uint64_t value, int bytes) {
  std::string out;
  for (int i = 0; i < bytes; ++i) out.push_back(char((value >> (8 * i)) & 0xff));
  return out;
}

// A checkpoint file's bytes built here from the documented layout, with a valid checksum.
std::string compose_checkpoint(const std::string& fingerprint, const std::string& payload) {
  return std::string(kCheckpointMagic) + little_endian(kCheckpointFormatVersion, 4) +
         little_endian(fingerprint.size(), 8) + fingerprint + little_endian(payload.size(), 8) +
         payload + little_endian(fnv1a_64(payload, fnv1a_64(fingerprint)), 8);
}

// Each test's own folder, removed afterwards.
class CheckpointTest : public ::testing::Test {
 protected:
  void SetUp() override {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    directory_ =
        fs::path(::testing::TempDir()) /
        ("nsr_checkpoint_test_" + std::string(info->name()) + "_" + std::to_string(::getpid()));
    fs::remove_all(directory_);
    fs::create_directories(directory_);
  }
  void TearDown() override { fs::remove_all(directory_); }

  // A path in the test's folder.
  std::string file(const std::string& name) const { return (directory_ / name).string(); }

  // Expects read_checkpoint(path) into `trainer` to throw a std::runtime_error whose message
  // names the file and contains `what`, and the trainer to be unchanged.
  static void expect_read_error(const std::string& path, Trainer& trainer,
                                const std::string& what) {
    const TrainerState before = capture(trainer);
    try {
      read_checkpoint(path, trainer);
      ADD_FAILURE() << "read_checkpoint(" << path << ") did not throw";
    } catch (const std::runtime_error& error) {
      EXPECT_THAT(error.what(), HasSubstr(path));
      EXPECT_THAT(error.what(), HasSubstr(what));
      EXPECT_EQ(std::string(error.what()).find('\n'), std::string::npos) << "not one line";
    }
    expect_identical(before, capture(trainer));
  }

  fs::path directory_;  // removed by TearDown
};

// ---------------------------------------------------------------------------------------------
// Resuming
// ---------------------------------------------------------------------------------------------

// Run A: 2 epochs straight. Run B: 1 epoch, checkpoint with buffers, a fresh trainer reads it
// and runs the second epoch. The states and the second epoch's reports must be bit-identical.
void expect_resume_is_bit_identical(const TrainerSettings& settings, const std::string& path) {
  const int cycles = settings.cycles_per_epoch;
  Trainer straight(settings, point_envs());
  run_cycles(straight, cycles);
  const auto straight_second_epoch = run_cycles(straight, cycles);
  EXPECT_TRUE(straight.finished());

  std::vector<std::vector<double>> resumed_second_epoch;
  {
    Trainer first_half(settings, point_envs());
    run_cycles(first_half, cycles);
    write_checkpoint(path, first_half, /*with_buffers=*/true);
  }
  Trainer resumed(settings, point_envs());
  read_checkpoint(path, resumed);
  EXPECT_EQ(resumed.cycles_done(), cycles);
  resumed_second_epoch = run_cycles(resumed, cycles);
  EXPECT_TRUE(resumed.finished());

  expect_identical(capture(straight), capture(resumed));
  ASSERT_EQ(straight_second_epoch.size(), resumed_second_epoch.size());
  for (int c = 0; c < cycles; ++c)
    EXPECT_EQ(straight_second_epoch[c], resumed_second_epoch[c]) << "cycle " << c;
  // The evaluations of the second epoch were run and agree (success rates are in the reports).
  EXPECT_EQ(straight_second_epoch.back()[5], 1.0);
}

TEST_F(CheckpointTest, ResumeIsBitIdenticalWithNsr) {
  expect_resume_is_bit_identical(small_settings(WeightingMode::kNsr), file("nsr.ckpt"));
}

TEST_F(CheckpointTest, ResumeIsBitIdenticalWithTwoWorkersOnTwoThreads) {
  // "random" draws its weights from the workers' streams, so those must resume exactly too.
  TrainerSettings settings = small_settings(WeightingMode::kRandom, /*workers=*/2, /*threads=*/2);
  settings.rollouts_per_worker = 2;
  expect_resume_is_bit_identical(settings, file("two_workers.ckpt"));
}

TEST_F(CheckpointTest, ResumeIsBitIdenticalWithCounts) {
  expect_resume_is_bit_identical(small_settings(WeightingMode::kCounts), file("counts.ckpt"));
}

TEST_F(CheckpointTest, WithoutBuffersTheStateLoadsAndTrainingContinues) {
  const TrainerSettings settings = small_settings();
  Trainer writer(settings, point_envs());
  run_cycles(writer, settings.cycles_per_epoch);
  const std::string path = file("no_buffers.ckpt");
  write_checkpoint(path, writer, /*with_buffers=*/false);
  EXPECT_LT(fs::file_size(path), 200000u);

  Trainer reader(settings, point_envs());
  read_checkpoint(path, reader);
  // Everything but the buffers is restored...
  const TrainerState written = capture(writer), read = capture(reader);
  for (std::size_t i = 0; i < written.fields.size(); ++i) {
    if (written.fields[i].first.find("buffer") == std::string::npos) {
      EXPECT_TRUE(written.fields[i].second == read.fields[i].second)
          << written.fields[i].first << " differs";
    }
  }
  EXPECT_EQ(reader.worker(0).buffer().size_episodes(), 0);
  // ...and training goes on from the restored networks with an empty buffer. It is not
  // bit-identical with a run that kept its buffer: the updates sample from fewer episodes.
  for (int c = 0; c < settings.cycles_per_epoch; ++c) {
    const CycleReport report = reader.run_cycle();
    EXPECT_TRUE(std::isfinite(report.actor_loss) && std::isfinite(report.critic_loss));
  }
  EXPECT_TRUE(reader.finished());
  EXPECT_EQ(reader.worker(0).buffer().size_episodes(), settings.cycles_per_epoch);
}

// ---------------------------------------------------------------------------------------------
// Bad files
// ---------------------------------------------------------------------------------------------

// The error tests' fixture: a checkpoint of a 1-cycle run, and a reader of the same settings
// that has run 2 cycles of its own (so a record applied by mistake would show).
class CheckpointErrorTest : public CheckpointTest {
 protected:
  void SetUp() override {
    CheckpointTest::SetUp();
    Trainer writer(settings_, point_envs());
    writer.run_cycle();
    good_path_ = file("good.ckpt");
    write_checkpoint(good_path_, writer, /*with_buffers=*/true);
    good_ = read_bytes(good_path_);
    reader_ = std::make_unique<Trainer>(settings_, point_envs());
    reader_->run_cycle();
    reader_->run_cycle();
  }

  // The reader.
  Trainer& reader() { return *reader_; }

  TrainerSettings settings_ = small_settings();  // writer's and reader's
  std::string good_path_;                        // a valid checkpoint
  std::string good_;                             // its bytes
  std::unique_ptr<Trainer> reader_;              // built by SetUp
};

TEST_F(CheckpointErrorTest, AGoodFileReads) {
  read_checkpoint(good_path_, reader());
  EXPECT_EQ(reader().cycles_done(), 1);
}

TEST_F(CheckpointErrorTest, MissingFile) {
  expect_read_error(file("missing.ckpt"), reader(), "no such file");
}

TEST_F(CheckpointErrorTest, ADirectoryIsNotACheckpoint) {
  fs::create_directories(file("folder.ckpt"));
  expect_read_error(file("folder.ckpt"), reader(), "not a regular file");
}

TEST_F(CheckpointErrorTest, BadMagic) {
  std::string bytes = good_;
  bytes[3] = 'X';
  write_bytes(file("magic.ckpt"), bytes);
  expect_read_error(file("magic.ckpt"), reader(), "not a checkpoint (bad magic)");
  write_bytes(file("text.ckpt"), "epoch,success\n1,0.5\n");
  expect_read_error(file("text.ckpt"), reader(), "not a checkpoint (bad magic)");
}

TEST_F(CheckpointErrorTest, UnsupportedVersion) {
  std::string bytes = good_;
  bytes.replace(kCheckpointMagic.size(), 4, little_endian(99, 4));
  write_bytes(file("version.ckpt"), bytes);
  expect_read_error(file("version.ckpt"), reader(), "unsupported format version 99");
}

TEST_F(CheckpointErrorTest, Truncated) {
  // Cut anywhere: in the magic, the header, the fingerprint, the payload, the checksum.
  const std::size_t fingerprint_end =
      kCheckpointMagic.size() + 4 + 8 + resume_fingerprint(reader()).size();
  for (std::size_t keep :
       {std::size_t(0), std::size_t(5), kCheckpointMagic.size() + 6, fingerprint_end - 3,
        fingerprint_end + 4, good_.size() / 2, good_.size() - 9, good_.size() - 1}) {
    SCOPED_TRACE("kept " + std::to_string(keep) + " of " + std::to_string(good_.size()));
    write_bytes(file("truncated.ckpt"), good_.substr(0, keep));
    expect_read_error(file("truncated.ckpt"), reader(), "truncated");
  }
}

TEST_F(CheckpointErrorTest, CorruptedPayloadByte) {
  for (std::size_t offset : {good_.size() / 2, good_.size() - 20, good_.size() - 3}) {
    SCOPED_TRACE("byte " + std::to_string(offset));
    std::string bytes = good_;
    bytes[offset] = char(bytes[offset] ^ 0x10);
    write_bytes(file("corrupted.ckpt"), bytes);
    expect_read_error(file("corrupted.ckpt"), reader(), "corrupted (checksum mismatch)");
  }
}

TEST_F(CheckpointErrorTest, TrailingBytes) {
  write_bytes(file("trailing.ckpt"), good_ + "junk");
  expect_read_error(file("trailing.ckpt"), reader(), "corrupted: 4 unexpected bytes");
}

TEST_F(CheckpointErrorTest, OtherWorkerCount) {
  Trainer two_workers(small_settings(WeightingMode::kNsr, /*workers=*/2), point_envs());
  expect_read_error(good_path_, two_workers,
                    "mismatched run: written for workers=1; this run has workers=2");
}

TEST_F(CheckpointErrorTest, OtherWeightingAndEnvironment) {
  TrainerSettings settings = small_settings(WeightingMode::kNone);
  PointGoalEnvConfig config;
  config.max_episode_steps = 40;
  Trainer other(settings, point_envs(config));
  expect_read_error(good_path_, other,
                    "written for env.max_episode_steps=50, weighting=nsr; this run has "
                    "env.max_episode_steps=40, weighting=none");
}

TEST_F(CheckpointErrorTest, OtherSeed) {
  TrainerSettings settings = settings_;
  settings.seed = 12;
  Trainer other(settings, point_envs());
  expect_read_error(good_path_, other, "written for seed=11; this run has seed=12");
}

TEST_F(CheckpointErrorTest, ARecordTheTrainerRejectsIsRolledBack) {
  // A file that is intact (valid checksum, this run's fingerprint) but whose record is cut
  // short inside the last worker's buffer: Trainer::load fails after it has overwritten the
  // learner, so read_checkpoint must put the old state back.
  Trainer writer(settings_, point_envs());
  writer.run_cycle();
  std::stringstream payload;
  writer.save(payload, /*with_buffers=*/true);
  const std::string record = payload.str();
  write_bytes(file("short_record.ckpt"),
              compose_checkpoint(resume_fingerprint(writer), record.substr(0, record.size() - 64)));
  // The composed file of the whole record reads (so the layout here is the documented one).
  write_bytes(file("composed.ckpt"), compose_checkpoint(resume_fingerprint(writer), record));

  // A twin of the reader that sees no failed read: both must go on identically.
  Trainer twin(settings_, point_envs());
  twin.run_cycle();
  twin.run_cycle();
  expect_read_error(file("short_record.ckpt"), reader(), "the state does not fit this trainer");
  expect_identical(capture(twin), capture(reader()));
  twin.run_cycle();
  reader().run_cycle();
  expect_identical(capture(twin), capture(reader()));

  // A record with bytes left over after the trainer's state is rejected the same way.
  write_bytes(file("long_record.ckpt"),
              compose_checkpoint(resume_fingerprint(writer), record + "1234"));
  expect_read_error(file("long_record.ckpt"), reader(), "4 bytes of the state record");

  read_checkpoint(file("composed.ckpt"), reader());
  expect_identical(capture(writer), capture(reader()));
}

// ---------------------------------------------------------------------------------------------
// Atomic writes
// ---------------------------------------------------------------------------------------------

TEST_F(CheckpointTest, NoTemporaryFileIsLeftAndAnOverwriteReplacesTheFile) {
  const TrainerSettings settings = small_settings();
  Trainer trainer(settings, point_envs());
  trainer.run_cycle();
  const std::string path = file("run.ckpt");
  write_checkpoint(path, trainer, true);
  EXPECT_TRUE(fs::is_regular_file(path));
  EXPECT_EQ(read_bytes(path).substr(0, kCheckpointMagic.size()), kCheckpointMagic);

  trainer.run_cycle();
  write_checkpoint(path, trainer, true);
  Trainer reader(settings, point_envs());
  read_checkpoint(path, reader);
  expect_identical(capture(trainer), capture(reader));
  // Only the checkpoint is in the folder.
  EXPECT_EQ(std::distance(fs::directory_iterator(directory_), fs::directory_iterator()), 1);
}

// A file-size limit for this process while it lives (SIGXFSZ ignored, so that a write past it
// fails with EFBIG as a full disk fails with ENOSPC); the old limit and handler afterwards.
class FileSizeLimit {
 public:
  // Limits files to `bytes`.
  explicit FileSizeLimit(rlim_t bytes) {
    ::getrlimit(RLIMIT_FSIZE, &old_limit_);
    old_handler_ = ::signal(SIGXFSZ, SIG_IGN);
    const rlimit limit{bytes, old_limit_.rlim_max};
    applied_ = ::setrlimit(RLIMIT_FSIZE, &limit) == 0;
  }
  // Restores the old limit and handler.
  ~FileSizeLimit() {
    ::setrlimit(RLIMIT_FSIZE, &old_limit_);
    ::signal(SIGXFSZ, old_handler_);
  }
  FileSizeLimit(const FileSizeLimit&) = delete;
  FileSizeLimit& operator=(const FileSizeLimit&) = delete;
  // Whether the limit is in force.
  bool applied() const { return applied_; }

 private:
  rlimit old_limit_{};                  // the limit before
  sighandler_t old_handler_ = nullptr;  // SIGXFSZ's handler before
  bool applied_ = false;                // setrlimit succeeded
};

TEST_F(CheckpointTest, AFailedWriteLosesNothingAlreadyWritten) {
  const TrainerSettings settings = small_settings();
  Trainer trainer(settings, point_envs());
  trainer.run_cycle();
  const std::string path = file("run.ckpt");
  write_checkpoint(path, trainer, true);
  const std::string first = read_bytes(path);
  const TrainerState first_state = capture(trainer);

  // The newer state does not fit under a file-size limit (in the middle of the replay buffer's
  // record): the write fails with one line naming the checkpoint and the reason, and the older
  // checkpoint is still there, byte for byte, and still loads; no temporary file is left.
  trainer.run_cycle();
  {
    FileSizeLimit limit(first.size() / 2);
    ASSERT_TRUE(limit.applied());
    try {
      write_checkpoint(path, trainer, true);
      ADD_FAILURE() << "write_checkpoint did not throw";
    } catch (const std::runtime_error& error) {
      EXPECT_EQ(std::string(error.what()),
                "cannot write checkpoint '" + path + "': File too large");
    }
  }
  EXPECT_EQ(read_bytes(path), first);
  EXPECT_EQ(std::distance(fs::directory_iterator(directory_), fs::directory_iterator()), 1);
  Trainer reader(settings, point_envs());
  read_checkpoint(path, reader);
  expect_identical(first_state, capture(reader));

  // A killed write's temporary file (another process's name) is no obstacle; it is left for
  // the resume to remove (experiments/training_run.cpp).
  const std::string stale = file(".run.tmp-999999-0.ckpt");
  write_bytes(stale, "half a checkpoint");
  write_checkpoint(path, trainer, true);
  EXPECT_EQ(read_bytes(stale), "half a checkpoint");
  read_checkpoint(path, reader);
  expect_identical(capture(trainer), capture(reader));
}

TEST_F(CheckpointTest, WritingIntoAMissingFolderOrUnderAFileThrows) {
  Trainer trainer(small_settings(), point_envs());
  for (const std::string& path : {file("no/such/folder/run.ckpt"), file("plain_file/run.ckpt")}) {
    SCOPED_TRACE(path);
    write_bytes(file("plain_file"), "a file, not a folder");
    try {
      write_checkpoint(path, trainer, false);
      ADD_FAILURE() << "write_checkpoint did not throw";
    } catch (const std::runtime_error& error) {
      EXPECT_THAT(error.what(), HasSubstr(path));
      EXPECT_THAT(error.what(), HasSubstr("cannot create a temporary file in"));
    }
    EXPECT_FALSE(fs::exists(path));
  }
  EXPECT_EQ(read_bytes(file("plain_file")), "a file, not a folder");
  EXPECT_EQ(std::distance(fs::directory_iterator(directory_), fs::directory_iterator()), 1);
}

TEST(CheckpointFingerprintTest, NamesWhatMustMatch) {
  GoalEnvSpec spec{"FetchPush", 25, 3, 4, 50};
  const std::string text = resume_fingerprint(small_settings(), spec, 2, 1);
  for (const char* line : {"env.id=FetchPush\n", "env.observation_size=25\n", "processes=2\n",
                           "rank=1\n", "workers=1\n", "batch_size=32\n", "weighting=nsr\n",
                           "ddpg.hidden_size=32\n", "rollouts_per_worker=1\n", "seed=11\n",
                           "reset_rejection_threshold=0.02\n", "ddpg.gamma=0.98\n"})
    EXPECT_THAT(text, HasSubstr(line));
  // The epoch count, the evaluation schedule and the threads may change on a resume.
  TrainerSettings longer = small_settings();
  longer.epochs = 100;
  longer.threads = 4;
  longer.evaluation_episodes_per_worker = 7;
  longer.evaluate_every_cycle_epochs = 0;
  EXPECT_EQ(resume_fingerprint(longer, spec, 2, 1), text);
}

TEST(CheckpointFingerprintTest, Fnv1aKnownValues) {
  EXPECT_EQ(fnv1a_64(""), 0xcbf29ce484222325ull);
  EXPECT_EQ(fnv1a_64("a"), 0xaf63dc4c8601ec8cull);
  EXPECT_EQ(fnv1a_64("foobar"), 0x85944171f73967e8ull);
  EXPECT_EQ(fnv1a_64("bar", fnv1a_64("foo")), fnv1a_64("foobar"));
}

}  // namespace
}  // namespace nsr::rl
