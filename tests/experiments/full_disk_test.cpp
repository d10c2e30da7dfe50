// A full disk: when a checkpoint, a progress.csv row, a TensorBoard record, a PNG or an MP4 cannot
// be written, the command stops with a one-line error naming the file and exit status 1, every file
// that was there before is intact, and the previous checkpoint still loads: `nsr train --resume`
// continues once the fault is gone, to the same files as an uninterrupted run (but for the
// wall-clock fields, tests/experiments/fault_injection.h). The PNG and MP4 tests only in a build
// with rendering (NSR_WITH_RENDER).
//
// The faults: a file-size limit (RLIMIT_FSIZE, as `ulimit -f`, with SIGXFSZ ignored, so that a
// write past it fails with EFBIG as a full disk fails with ENOSPC) set in the child `nsr`
// process only, at a size that the file under test is the first to cross; and a read-only
// folder (root's permission override dropped from the child, where it runs as root).

#include <gtest/gtest.h>
#include <signal.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <string>
#include <vector>

#include "experiments/progress_log.h"
#include "experiments/rendering.h"
#include "experiments/run_folder.h"
#include "experiments/tensorboard_writer.h"
#include "tests/experiments/child_process.h"
#include "tests/experiments/fault_injection.h"
#include "tests/experiments/scratch_folder.h"

namespace nsr::experiments {
namespace {

namespace fs = std::filesystem;
using ::nsr::test_support::checkpoint_state;
using ::nsr::test_support::ChildExit;
using ::nsr::test_support::ChildFaults;
using ::nsr::test_support::file_size_limit;
using ::nsr::test_support::files_below;
using ::nsr::test_support::lines_of;
using ::nsr::test_support::permissions_respected;
using ::nsr::test_support::progress_state;
using ::nsr::test_support::read_text;
using ::nsr::test_support::run_child;
using ::nsr::test_support::start_faulty_process;
using ::nsr::test_support::wait_for;

// Cycles per epoch and epochs of the config (the references: 1 epoch, and all of them).
constexpr int kCyclesPerEpoch = 16;
constexpr int kEpochs = 3;

// The text of every file below `folder`, by relative path.
std::map<std::string, std::string> snapshot_of(const fs::path& folder) {
  std::map<std::string, std::string> files;
  for (const std::string& file : files_below(folder)) files[file] = read_text(folder / file);
  return files;
}

// Checks that `output` is exactly one line "<command>: error: ...", naming `file` and saying
// `reason`.
void expect_one_error_line(const ChildExit& result, const std::string& command,
                           const fs::path& file, const std::string& reason) {
  EXPECT_EQ(result.exit_code, 1) << result.output;
  EXPECT_EQ(result.signal, 0) << result.output;
  const std::vector<std::string> lines = lines_of(result.output);
  ASSERT_EQ(lines.size(), 1u) << result.output;
  std::cout << "  " << lines[0] << '\n';  // for the record
  EXPECT_EQ(lines[0].rfind(command + ": error: ", 0), 0u) << result.output;
  EXPECT_NE(lines[0].find(file.string()), std::string::npos) << "names no " << file << ":\n"
                                                             << result.output;
  EXPECT_NE(lines[0].find(reason), std::string::npos) << result.output;
}

// Checks that every file of `before` is still in `folder` with the same bytes, except those
// named in `changed_by_design` and, for `appended`, that the old bytes are still their start.
void expect_intact(const std::map<std::string, std::string>& before, const fs::path& folder,
                   const std::vector<std::string>& appended = {},
                   const std::vector<std::string>& changed_by_design = {}) {
  for (const auto& [file, text] : before) {
    SCOPED_TRACE(file);
    if (std::find(changed_by_design.begin(), changed_by_design.end(), file) !=
        changed_by_design.end())
      continue;
    ASSERT_TRUE(fs::exists(folder / file)) << "lost";
    const std::string now = read_text(folder / file);
    if (std::find(appended.begin(), appended.end(), file) != appended.end()) {
      EXPECT_EQ(now.substr(0, text.size()), text) << "its old bytes changed";
    } else {
      EXPECT_TRUE(now == text) << "changed";
    }
  }
}

// Checks that no temporary file (a name with ".tmp") is left below `folder`.
void expect_no_temporary_files(const fs::path& folder) {
  for (const std::string& file : files_below(folder))
    EXPECT_EQ(file.find(".tmp"), std::string::npos) << "left behind: " << file;
}

// Whether the event file at `path` is whole TFRecords from its first byte to its last (no torn
// record at its end).
bool ends_with_a_complete_record(const fs::path& path) {
  const std::string bytes = read_text(path);
  std::size_t position = 0;
  while (bytes.size() - position >= 12) {
    std::uint64_t length = 0;
    for (int i = 0; i < 8; ++i)
      length |= std::uint64_t(std::uint8_t(bytes[position + i])) << (8 * i);
    if (length > bytes.size() - position - 16) return false;
    position += 12 + length + 4;
  }
  return position == bytes.size();
}

// Checks the finished run at `folder` against the uninterrupted `reference`: the checkpoint and
// progress.csv the same but for their wall-clock fields, progress.csv's rows each cycle once.
void expect_same_run(const fs::path& reference, const fs::path& folder) {
  SCOPED_TRACE(folder.string());
  EXPECT_TRUE(RunFolder(folder).finished());
  EXPECT_TRUE(checkpoint_state(folder / "checkpoint.ckpt") ==
              checkpoint_state(reference / "checkpoint.ckpt"))
      << "the checkpoints differ beyond their wall-clock fields";
  EXPECT_EQ(progress_state(folder / "progress.csv"), progress_state(reference / "progress.csv"));
  const std::vector<ProgressRow> rows = ProgressLog::read(folder / "progress.csv");
  ASSERT_EQ(rows.size(), std::size_t(kEpochs * kCyclesPerEpoch));
  for (std::size_t i = 0; i < rows.size(); ++i) EXPECT_EQ(rows[i].cycle, std::int64_t(i));
}

// ---------------------------------------------------------------------------------------------
// The fixture: a small config, and its uninterrupted runs of 1 and of all epochs (made once)
// ---------------------------------------------------------------------------------------------

class FullDiskTest : public ::testing::Test {
 protected:
  // The references' folder (made on first use: the picture tests need none).
  static const fs::path& references() {
    static const fs::path folder = make_references();
    return folder;
  }
  // The config file.
  static fs::path config() { return references() / "small.yaml"; }
  // The uninterrupted run of one epoch, and of all kEpochs.
  static fs::path one_epoch() { return references() / "one" / "small" / "seed0"; }
  static fs::path all_epochs() { return references() / "all" / "small" / "seed0"; }

  // Writes the config and runs the references; returns their folder.
  static fs::path make_references() {
    const fs::path folder = fs::temp_directory_path() /
                            ("nsr_full_disk_test_" + std::to_string(::getpid()) + "_references");
    fs::remove_all(folder);
    fs::create_directories(folder);
    std::ofstream(folder / "small.yaml") << "# FetchReach, 1 worker, 16 short cycles an epoch.\n"
                                         << "name: small\n"
                                         << "task: FetchReach\n"
                                         << "epochs: " << kEpochs << "\n"
                                         << "cycles_per_epoch: " << kCyclesPerEpoch << "\n"
                                         << "updates_per_cycle: 2\n"
                                         << "batch_size: 32\n"
                                         << "hidden_size: 16\n"
                                         << "rnd_hidden_size: 8\n"
                                         << "buffer_size: 20000\n"
                                         << "evaluation_episodes: 1\n"
                                         << "checkpoint_every_epochs: 1\n";
    for (const auto& [runs, epochs] : {std::pair{"one", 1}, std::pair{"all", kEpochs}}) {
      const ChildExit result = run_child(
          NSR_PROGRAM,
          {"train", (folder / "small.yaml").string(), "runs_dir=" + (folder / runs).string(),
           "epochs=" + std::to_string(epochs), "--quiet"},
          folder / (std::string(runs) + ".out"));
      EXPECT_EQ(result.exit_code, 0) << result.output;
    }
    return folder;
  }
  // Whether the references were made (and so are to be removed).
  static bool& references_made() {
    static bool made = false;
    return made;
  }

  static void TearDownTestSuite() {
    if (references_made()) fs::remove_all(references());
  }

  void SetUp() override { root_ = ::nsr::test_support::fresh_test_folder("nsr_full_disk_test"); }
  // Makes the references (once) and checks them; call first in a training test.
  static void need_references() {
    references_made() = true;
    ASSERT_TRUE(RunFolder(all_epochs()).finished()) << "the references were not made";
  }
  void TearDown() override {
    // Writable again, so that the folder can be removed.
    for (const auto& entry : fs::recursive_directory_iterator(root_))
      if (entry.is_directory()) fs::permissions(entry.path(), fs::perms::owner_all);
    fs::permissions(root_, fs::perms::owner_all);
    if (!HasFailure()) fs::remove_all(root_);
  }

  // `nsr words...` with `faults`, to its end.
  ChildExit nsr(const std::vector<std::string>& words, const ChildFaults& faults = {}) {
    return run_child(NSR_PROGRAM, words, root_ / ("run" + std::to_string(++runs_) + ".out"),
                     faults);
  }
  // A copy of the one-epoch reference run (finished, a checkpoint at cycle 16) as `run`.
  fs::path copy_of_one_epoch() {
    const fs::path folder = root_ / "run";
    fs::copy(one_epoch(), folder, fs::copy_options::recursive);
    return folder;
  }
  // `nsr train --resume folder [overrides]` without faults, which must finish.
  void resume_to_the_end(const fs::path& folder, const std::vector<std::string>& overrides = {}) {
    std::vector<std::string> words{"train", "--resume", folder.string(), "--quiet"};
    words.insert(words.end(), overrides.begin(), overrides.end());
    const ChildExit result = nsr(words);
    ASSERT_EQ(result.exit_code, 0) << result.output;
    expect_same_run(all_epochs(), folder);
  }

  fs::path root_;
  int runs_ = 0;
};

// ---------------------------------------------------------------------------------------------
// Training: checkpoint, progress.csv, TensorBoard, video
// ---------------------------------------------------------------------------------------------

TEST_F(FullDiskTest, CheckpointThatCannotBeWrittenStopsTheRunAndKeepsThePreviousOne) {
  ASSERT_NO_FATAL_FAILURE(need_references());
  // Room for the first checkpoint (end of epoch 0), not the second (its buffer is fuller).
  const std::uint64_t limit = fs::file_size(one_epoch() / "checkpoint.ckpt") + 1000;
  const fs::path folder = root_ / "runs" / "small" / "seed0";
  const ChildExit result =
      nsr({"train", config().string(), "runs_dir=" + (root_ / "runs").string(), "--quiet"},
          file_size_limit(limit));
  expect_one_error_line(result, "nsr train", folder / "checkpoint.ckpt", "File too large");
  EXPECT_TRUE(checkpoint_state(folder / "checkpoint.ckpt") ==
              checkpoint_state(one_epoch() / "checkpoint.ckpt"))
      << "the first checkpoint is not the one of epoch 0";
  EXPECT_FALSE(RunFolder(folder).finished());
  expect_no_temporary_files(folder);
  // progress.csv: both epochs' complete rows, the same as the uninterrupted run's.
  const std::string progress = progress_state(folder / "progress.csv");
  EXPECT_EQ(lines_of(progress).size(), std::size_t(1 + 2 * kCyclesPerEpoch)) << progress;
  EXPECT_EQ(progress, progress_state(all_epochs() / "progress.csv").substr(0, progress.size()));

  resume_to_the_end(folder);
}

TEST_F(FullDiskTest, ProgressRowThatCannotBeWrittenLeavesTheFileAsItWas) {
  ASSERT_NO_FATAL_FAILURE(need_references());
  const fs::path folder = copy_of_one_epoch();
  const auto before = snapshot_of(folder);
  // Room for the progress.csv there is, not one row more; train.log stays below it.
  const std::uint64_t size = fs::file_size(folder / "progress.csv");
  ASSERT_GT(size, fs::file_size(folder / "train.log") + 400) << "train.log would fail first";
  const ChildExit result =
      nsr({"train", "--resume", folder.string(), "epochs=" + std::to_string(kEpochs), "--quiet"},
          file_size_limit(size + 20));
  expect_one_error_line(result, "nsr train", folder / "progress.csv", "File too large");
  // The failed row was cut off again: progress.csv byte for byte as it was. The resume's
  // override (epochs) is in config.yaml and the run is no longer finished, by design.
  expect_intact(before, folder, {"train.log"}, {"config.yaml", "finished"});
  EXPECT_EQ(read_text(folder / "progress.csv"), before.at("progress.csv"));
  expect_no_temporary_files(folder);

  resume_to_the_end(folder);
}

TEST_F(FullDiskTest, TensorBoardRecordThatCannotBeWrittenStopsTheRunAtACompleteRecord) {
  ASSERT_NO_FATAL_FAILURE(need_references());
  // A run stopped (Ctrl-C) after its first cycle or two: small files, so that the resumed run's
  // new event file is the first to cross the limit (it grows fastest).
  const fs::path folder = root_ / "runs" / "small" / "seed0";
  const fs::path output = root_ / "stopped.out";
  const pid_t pid = start_faulty_process(
      NSR_PROGRAM, {"train", config().string(), "runs_dir=" + (root_ / "runs").string(), "--quiet"},
      output, {});
  ASSERT_GT(pid, 0);
  wait_for(
      [&] {
        try {
          return !ProgressLog::read(folder / "progress.csv").empty();
        } catch (const std::exception&) {
          return false;  // not there yet
        }
      },
      60.0);
  ::kill(pid, SIGINT);
  const ChildExit stopped = ::nsr::test_support::wait_child(pid, output);
  ASSERT_EQ(stopped.exit_code, 130) << stopped.output;
  const auto before = snapshot_of(folder);

  // The limit: the largest file after the resume's "resumed at cycle N: <banner>" log line,
  // plus room for a row or two (the event file crosses it after a few cycles).
  const std::string started = lines_of(before.at("train.log")).front();
  const std::uint64_t log_size = before.at("train.log").size() + started.size() + 24;
  const std::uint64_t limit =
      std::max<std::uint64_t>(before.at("progress.csv").size(), log_size) + 150;
  ASSERT_LT(before.at("progress.csv").size() + 5 * 80, limit) << "progress.csv would fail first";
  const ChildExit result =
      nsr({"train", "--resume", folder.string(), "--quiet"}, file_size_limit(limit));
  ASSERT_EQ(result.exit_code, 1) << result.output;
  std::vector<fs::path> event_files;
  for (const std::string& file : files_below(folder / "tensorboard")) {
    if (!before.contains("tensorboard/" + file))
      event_files.push_back(folder / "tensorboard" / file);
  }
  ASSERT_EQ(event_files.size(), 1u);
  expect_one_error_line(result, "nsr train", event_files.front(), "File too large");
  // The new event file ends with its last complete record (the torn one was cut off).
  EXPECT_NO_THROW(read_tensorboard_scalars(event_files.front()));
  EXPECT_TRUE(ends_with_a_complete_record(event_files.front())) << "a torn record at its end";
  expect_intact(before, folder, {"train.log", "progress.csv"});
  EXPECT_EQ(read_text(folder / "progress.csv").back(), '\n');

  resume_to_the_end(folder);
  EXPECT_NO_THROW(read_tensorboard_scalars(folder / "tensorboard"));
}

#if NSR_WITH_RENDER  // a build without rendering refuses videos (no_rendering_command_test)
TEST_F(FullDiskTest, TrainingVideoThatCannotBeWrittenStopsTheRunAndLeavesNoPartialVideo) {
  ASSERT_NO_FATAL_FAILURE(need_references());
  const fs::path folder = copy_of_one_epoch();
  const auto before = snapshot_of(folder);
  // A video after epoch 1 (before any checkpoint: every 5 epochs), under a limit that every
  // other file of the run stays below and the video (about 20 kB) does not.
  const std::uint64_t limit = 12000;
  const ChildExit result =
      nsr({"train", "--resume", folder.string(), "epochs=" + std::to_string(kEpochs),
           "video_every_epochs=1", "checkpoint_every_epochs=5", "--quiet"},
          file_size_limit(limit));
  expect_one_error_line(
      result, "nsr train",
      folder / "videos" / ("rl-video-episode-" + std::to_string(2 * kCyclesPerEpoch) + ".mp4"),
      "File too large");
  expect_intact(before, folder, {"train.log", "progress.csv"}, {"config.yaml", "finished"});
  EXPECT_TRUE(files_below(folder / "videos").empty()) << "a partial video";

  // Without videos (which do not change the training), it ends as the uninterrupted run.
  resume_to_the_end(folder, {"video_every_epochs=0"});
}
#endif  // NSR_WITH_RENDER

TEST_F(FullDiskTest, ReadOnlyRunFolderIsRefusedWithOneLineAndChangesNothing) {
  ASSERT_NO_FATAL_FAILURE(need_references());
  if (!::nsr::test_support::permissions_can_be_enforced())
    GTEST_SKIP() << "cannot drop root's permission override here";
  const fs::path folder = copy_of_one_epoch();
  const auto before = snapshot_of(folder);
  fs::permissions(folder, fs::perms::owner_read | fs::perms::owner_exec);
  const ChildExit result =
      nsr({"train", "--resume", folder.string(), "epochs=" + std::to_string(kEpochs), "--quiet"},
          permissions_respected());
  expect_one_error_line(result, "nsr train", folder / "finished", "Permission denied");
  expect_intact(before, folder);
  EXPECT_EQ(files_below(folder).size(), before.size());

  fs::permissions(folder, fs::perms::owner_all);
  resume_to_the_end(folder, {"epochs=" + std::to_string(kEpochs)});
}

TEST_F(FullDiskTest, ReadOnlyTensorBoardFolderIsRefusedWithOneLine) {
  ASSERT_NO_FATAL_FAILURE(need_references());
  if (!::nsr::test_support::permissions_can_be_enforced())
    GTEST_SKIP() << "cannot drop root's permission override here";
  const fs::path folder = copy_of_one_epoch();
  const auto before = snapshot_of(folder);
  fs::permissions(folder / "tensorboard", fs::perms::owner_read | fs::perms::owner_exec);
  const ChildExit result =
      nsr({"train", "--resume", folder.string(), "epochs=" + std::to_string(kEpochs), "--quiet"},
          permissions_respected());
  expect_one_error_line(result, "nsr train", folder / "tensorboard", "Permission denied");
  expect_intact(before, folder, {"train.log"}, {"config.yaml", "finished"});

  fs::permissions(folder / "tensorboard", fs::perms::owner_all);
  resume_to_the_end(folder, {"epochs=" + std::to_string(kEpochs)});
}

// ---------------------------------------------------------------------------------------------
// Pictures and videos: nsr snapshot (PNG), nsr render (MP4), only in a build with rendering
// ---------------------------------------------------------------------------------------------
#if NSR_WITH_RENDER

TEST_F(FullDiskTest, PngThatCannotBeWrittenKeepsTheOldPicture) {
  const fs::path picture = root_ / "scene.png";
  std::ofstream(picture) << "the old picture";
  const ChildExit result =
      nsr({"snapshot", "--env", "FetchReach", "--out", picture.string()}, file_size_limit(4000));
  expect_one_error_line(result, "nsr snapshot", picture, "");
  EXPECT_EQ(read_text(picture), "the old picture");
  expect_no_temporary_files(root_);

  if (!::nsr::test_support::permissions_can_be_enforced()) return;
  fs::permissions(root_, fs::perms::owner_read | fs::perms::owner_exec);
  const ChildExit refused =
      nsr({"snapshot", "--env", "FetchReach", "--out", picture.string()}, permissions_respected());
  fs::permissions(root_, fs::perms::owner_all);
  expect_one_error_line(refused, "nsr snapshot", picture, "");
  EXPECT_EQ(read_text(picture), "the old picture");
}

TEST_F(FullDiskTest, Mp4ThatCannotBeWrittenKeepsTheOldVideo) {
  const fs::path video = root_ / "scripted.mp4";
  std::ofstream(video) << "the old video";
  const std::vector<std::string> words{"render",   "--env",    "FetchReach",
                                       "--policy", "scripted", "--episodes",
                                       "1",        "--out",    video.string()};
  const ChildExit result = nsr(words, file_size_limit(4000));
  expect_one_error_line(result, "nsr render", video, "File too large");
  EXPECT_EQ(read_text(video), "the old video");
  expect_no_temporary_files(root_);

  if (!::nsr::test_support::permissions_can_be_enforced()) return;
  fs::permissions(root_, fs::perms::owner_read | fs::perms::owner_exec);
  const ChildExit refused = nsr(words, permissions_respected());
  fs::permissions(root_, fs::perms::owner_all);
  expect_one_error_line(refused, "nsr render", video, "");
  EXPECT_EQ(read_text(video), "the old video");
}

#endif  // NSR_WITH_RENDER

}  // namespace
}  // namespace nsr::experiments
