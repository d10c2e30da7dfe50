// Fuzz harness of the checkpoint files (rl/checkpoint): feeds read_checkpoint a file for a
// small trainer of the point task (two workers, replay buffers, RND). The first input byte
// picks how the rest is used:
//   even: the rest is the whole file (magic, version, fingerprint, sizes, checksum);
//   odd:  the rest is the state record (Trainer::save's payload), wrapped in a valid header
//         with this trainer's fingerprint and the right checksum, so that Trainer::load itself
//         is fuzzed rather than the checksum test.
// A file that loads must leave a trainer that saves again; the trainer is then reset to its
// first state, so that every input meets the same trainer.

#include <cstdint>
#include <memory>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "fuzz/fuzz_support.h"
#include "rl/checkpoint.h"
#include "rl/point_goal_env.h"
#include "rl/trainer.h"

namespace {

// ---------------------------------------------------------------------------------------------
// The trainer
// ---------------------------------------------------------------------------------------------

// A small, fast run of the point task: 2 workers, episodes of 5 steps, networks of 8 units, a
// buffer of 4 episodes per worker.
nsr::rl::TrainerSettings small_settings() {
  nsr::rl::TrainerSettings settings;
  settings.workers = 2;
  settings.threads = 1;
  settings.rollouts_per_worker = 1;
  settings.epochs = 1;
  settings.cycles_per_epoch = 2;
  settings.updates_per_cycle = 1;
  settings.batch_size = 4;
  settings.buffer_transitions = 4 * 5;
  settings.evaluation_episodes_per_worker = 1;
  settings.evaluate_every_cycle_epochs = 0;
  settings.weighting = nsr::rl::WeightingMode::kNsr;
  settings.ddpg.hidden_size = 8;
  settings.rnd.hidden_size = 8;
  settings.seed = 5;
  return settings;
}

// A new trainer of small_settings on point tasks of 5 steps.
std::unique_ptr<nsr::rl::Trainer> make_trainer() {
  nsr::rl::PointGoalEnvConfig config;
  config.max_episode_steps = 5;
  return std::make_unique<nsr::rl::Trainer>(small_settings(), [config](int global_index) {
    return std::make_unique<nsr::rl::PointGoalEnv>(config, std::uint64_t(100 + global_index));
  });
}

// The trainer every input is read into, and its first state.
struct Reader {
  std::unique_ptr<nsr::rl::Trainer> trainer = make_trainer();
  std::string first_state = [this] {
    std::ostringstream state;
    trainer->save(state, /*with_buffers=*/true);
    return state.str();
  }();
  std::string fingerprint = nsr::rl::resume_fingerprint(*trainer);
};

Reader& reader() {
  static Reader instance;
  return instance;
}

// ---------------------------------------------------------------------------------------------
// The file layout (rl/checkpoint.h)
// ---------------------------------------------------------------------------------------------

// `value` as `bytes` little-endian bytes appended to `out`.
void append_little_endian(std::string& out, std::uint64_t value, int bytes) {
  for (int i = 0; i < bytes; ++i) out += char((value >> (8 * i)) & 0xff);
}

// A whole checkpoint file holding `payload` for a trainer of `fingerprint`.
std::string checkpoint_file(const std::string& fingerprint, std::string_view payload) {
  std::string file(nsr::rl::kCheckpointMagic);
  append_little_endian(file, nsr::rl::kCheckpointFormatVersion, 4);
  append_little_endian(file, fingerprint.size(), 8);
  file += fingerprint;
  append_little_endian(file, payload.size(), 8);
  file += payload;
  append_little_endian(file, nsr::rl::fnv1a_64(payload, nsr::rl::fnv1a_64(fingerprint)), 8);
  return file;
}

// The payload of a checkpoint file written by write_checkpoint (no checks: our own file).
std::string payload_of(const std::string& file) {
  auto little_endian = [&](std::size_t at) {
    std::uint64_t value = 0;
    for (int i = 7; i >= 0; --i) value = (value << 8) | std::uint8_t(file[at + i]);
    return value;
  };
  const std::size_t fingerprint_at = nsr::rl::kCheckpointMagic.size() + 4;
  const std::size_t payload_size_at = fingerprint_at + 8 + little_endian(fingerprint_at);
  return file.substr(payload_size_at + 8, little_endian(payload_size_at));
}

}  // namespace

// ---------------------------------------------------------------------------------------------
// The harness
// ---------------------------------------------------------------------------------------------

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size == 0) return 0;
  Reader& read_into = reader();
  const std::string_view rest = nsr::fuzz::as_text(data + 1, size - 1);
  const std::filesystem::path path = nsr::fuzz::scratch_folder() / "checkpoint.bin";
  nsr::fuzz::write_file(
      path, (data[0] & 1) ? checkpoint_file(read_into.fingerprint, rest) : std::string(rest));
  try {
    nsr::rl::read_checkpoint(path.string(), *read_into.trainer);
  } catch (const std::runtime_error& error) {
    nsr::fuzz::expect_one_line_error(error);
    return 0;
  }
  // Loaded: the state saves again; then back to the first state.
  std::ostringstream saved;
  read_into.trainer->save(saved, /*with_buffers=*/true);
  if (!saved) nsr::fuzz::finding("a loaded checkpoint's state does not save");
  std::istringstream first(read_into.first_state);
  read_into.trainer->load(first);
  return 0;
}

// ---------------------------------------------------------------------------------------------
// Seeds: checkpoints the trainer writes after a cycle, with and without the buffers
// ---------------------------------------------------------------------------------------------

std::vector<nsr::fuzz::GeneratedSeed> nsr::fuzz::generated_seeds() {
  const std::unique_ptr<nsr::rl::Trainer> writer = make_trainer();
  writer->run_cycle();
  std::vector<GeneratedSeed> seeds;
  for (const bool with_buffers : {true, false}) {
    const std::filesystem::path path = scratch_folder() / "seed.ckpt";
    nsr::rl::write_checkpoint(path.string(), *writer, with_buffers);
    const std::string file = read_file(path);
    const std::string suffix = with_buffers ? "_with_buffers" : "_without_buffers";
    seeds.push_back({"file" + suffix, with_first_byte('\0', file)});
    seeds.push_back({"state" + suffix, with_first_byte('\1', payload_of(file))});
  }
  return seeds;
}
