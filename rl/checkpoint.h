#pragma once
// Checkpoint files of a training run: the whole state of one process's Trainer (actor, critic,
// targets, Adam moments, normalisers, counters, and per worker the random stream, the RND and
// optionally the replay buffer), so that a resumed run continues bit-identically.
//
// File layout (integers little-endian):
//   "NSRCKPT\n"                  8 bytes, the magic
//   format version               uint32 (kCheckpointFormatVersion)
//   fingerprint size, text       uint64, then the bytes of resume_fingerprint()
//   payload size, payload        uint64, then the bytes of Trainer::save
//   checksum                     uint64, FNV-1a 64 over the fingerprint text and the payload
// A checkpoint is written through io::AtomicFileWriter (a temporary file beside `path`, synced,
// renamed over `path`, the folder synced), so a failed write never leaves a half-written file at
// `path` nor clobbers the one that was there.

#include <cstdint>
#include <string>
#include <string_view>

#include "rl/goal_env.h"
#include "rl/trainer.h"
#include "rl/trainer_settings.h"

namespace nsr::rl {

// ---------------------------------------------------------------------------------------------
// Format constants
// ---------------------------------------------------------------------------------------------

// The first bytes of every checkpoint file.
inline constexpr std::string_view kCheckpointMagic = "NSRCKPT\n";
// The version of the layout above (and of Trainer::save's record) that this build writes and
// reads.
inline constexpr std::uint32_t kCheckpointFormatVersion = 1;

// ---------------------------------------------------------------------------------------------
// The fingerprint: what must match to resume
// ---------------------------------------------------------------------------------------------

// One "key=value" line per setting that shapes the training state or its trajectory: the
// environment's id and sizes, processes, rank and workers, the loop sizes but the epoch count
// (a run may be extended), replay and HER, exploration, reset rejection, the weighting, the
// RND and DDPG hyperparameters and the seed. Not included, as they do not change the training
// state: the epoch count, the evaluation schedule and episodes, and the thread count (which
// changes only the floating-point summation order, so a resume with other threads is not
// bit-identical).
std::string resume_fingerprint(const TrainerSettings& settings, const GoalEnvSpec& env_spec,
                               int process_count = 1, int rank = 0);
// The fingerprint of a trainer's run.
std::string resume_fingerprint(const Trainer& trainer);

// ---------------------------------------------------------------------------------------------
// Writing and reading
// ---------------------------------------------------------------------------------------------

// 64-bit FNV-1a of `bytes`, continuing from `hash` (the offset basis by default).
std::uint64_t fnv1a_64(std::string_view bytes, std::uint64_t hash = 0xcbf29ce484222325ull);

// Writes the trainer's state (with the replay buffers if `with_buffers`) to `path`, atomically
// (io::AtomicFileWriter: a temporary file beside it, synced, renamed over `path`). Throws
// std::runtime_error with one line naming the file and the reason ("cannot write checkpoint
// 'PATH': File too large") when it cannot be written; `path` is then untouched and the
// temporary file removed.
void write_checkpoint(const std::string& path, const Trainer& trainer, bool with_buffers);

// Restores the trainer's state from `path`. Throws std::runtime_error with a one-line message
// naming the file when it is missing or unreadable, not a checkpoint (bad magic), of another
// format version, truncated, corrupted (checksum mismatch, trailing bytes), written for another
// run (the fingerprint fields that differ; the learning rates may differ: a resume may change
// them, e.g. to continue a diverged run), or when Trainer::load rejects the record. The
// trainer is unchanged after any error: the whole file is read and verified before the state
// is loaded, and a failing load is rolled back from a snapshot taken just before (which costs
// a copy of the trainer's current buffers; nothing for a freshly built trainer).
void read_checkpoint(const std::string& path, Trainer& trainer);

}  // namespace nsr::rl
