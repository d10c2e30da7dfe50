#include "rl/checkpoint.h"

#include <algorithm>
#include <cerrno>
#include <charconv>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <istream>
#include <ostream>
#include <sstream>
#include <stdexcept>
#include <streambuf>
#include <utility>
#include <vector>

#include "io/atomic_file_writer.h"
#include "rl/sample_weighting.h"

namespace nsr::rl {

namespace {

// ---------------------------------------------------------------------------------------------
// Helpers: errors, numbers, little-endian integers
// ---------------------------------------------------------------------------------------------

// Throws the one-line error "checkpoint '<path>': <what>".
[[noreturn]] void fail(const std::string& path, const std::string& what) {
  throw std::runtime_error("checkpoint '" + path + "': " + what);
}

// The C library's text for the current errno.
std::string system_error_text() { return std::strerror(errno); }

// The shortest text that reads back as exactly `value` (float or double).
template <typename T>
std::string exact_number(T value) {
  char text[64];
  const auto result = std::to_chars(text, text + sizeof text, value);
  return std::string(text, result.ptr);
}

// Appends `value` as `bytes` little-endian bytes.
void append_little_endian(std::string& out, std::uint64_t value, int bytes) {
  for (int i = 0; i < bytes; ++i) out.push_back(char((value >> (8 * i)) & 0xff));
}

// Reads `bytes` little-endian bytes at `data`.
std::uint64_t parse_little_endian(const char* data, int bytes) {
  std::uint64_t value = 0;
  for (int i = 0; i < bytes; ++i) value |= std::uint64_t(std::uint8_t(data[i])) << (8 * i);
  return value;
}

// The config name of an overwrite policy.
const char* overwrite_name(OverwritePolicy policy) {
  return policy == OverwritePolicy::kFifo ? "fifo" : "random";
}

// ---------------------------------------------------------------------------------------------
// Streams: a hashing output to a C file, an input over bytes in memory
// ---------------------------------------------------------------------------------------------

// An unbuffered output stream buffer that writes to a C file (buffered by stdio) and hashes and
// counts every byte that passes. (A short write is the file's writer's to report.)
class HashingFileBuffer final : public std::streambuf {
 public:
  // Writes to `file`; the hash continues from `hash`.
  HashingFileBuffer(std::FILE* file, std::uint64_t hash) : file_(file), hash_(hash) {}
  // The hash and the count of the bytes written so far.
  std::uint64_t hash() const { return hash_; }
  std::uint64_t bytes() const { return bytes_; }

 protected:
  // Writes n bytes; returns how many were written.
  std::streamsize xsputn(const char* data, std::streamsize n) override {
    if (n <= 0) return 0;
    const std::size_t written = std::fwrite(data, 1, std::size_t(n), file_);
    hash_ = fnv1a_64(std::string_view(data, written), hash_);
    bytes_ += written;
    return std::streamsize(written);
  }
  // Writes one byte (there is no put area, so every single byte comes here).
  int_type overflow(int_type ch) override {
    if (traits_type::eq_int_type(ch, traits_type::eof())) return traits_type::not_eof(ch);
    const char byte = traits_type::to_char_type(ch);
    return xsputn(&byte, 1) == 1 ? ch : traits_type::eof();
  }

 private:
  std::FILE* file_;          // not owned
  std::uint64_t hash_;       // FNV-1a so far
  std::uint64_t bytes_ = 0;  // written so far
};

// An input stream buffer over bytes in memory (not copied; they must outlive it).
class MemoryBuffer final : public std::streambuf {
 public:
  // Reads `bytes`.
  explicit MemoryBuffer(std::string_view bytes) {
    char* begin = const_cast<char*>(bytes.data());  // never written through
    setg(begin, begin, begin + bytes.size());
  }
  // Bytes not read yet.
  std::size_t remaining() const { return std::size_t(egptr() - gptr()); }
};

// ---------------------------------------------------------------------------------------------
// Fingerprints
// ---------------------------------------------------------------------------------------------

// The "key=value" lines of a fingerprint, in order.
std::vector<std::pair<std::string, std::string>> fingerprint_fields(std::string_view text) {
  std::vector<std::pair<std::string, std::string>> fields;
  while (!text.empty()) {
    const std::size_t end = std::min(text.find('\n'), text.size());
    const std::string_view line = text.substr(0, end);
    const std::size_t equals = line.find('=');
    if (equals == std::string_view::npos)
      fields.emplace_back(std::string(line), "");
    else
      fields.emplace_back(std::string(line.substr(0, equals)),
                          std::string(line.substr(equals + 1)));
    text.remove_prefix(std::min(end + 1, text.size()));
  }
  return fields;
}

// The value of `key` among `fields`, or "(absent)".
std::string field_value(const std::vector<std::pair<std::string, std::string>>& fields,
                        const std::string& key) {
  for (const auto& [name, value] : fields)
    if (name == key) return value;
  return "(absent)";
}

// "written for a=1, b=2; this run has a=3, b=4", over the fields that differ ("" if none).
// Fields a resume may change: the learning rates are no part of the saved state (Adam keeps
// its moments and step count, the rate comes from the settings), so a run that diverged can
// continue from its last good checkpoint with smaller ones (its config.yaml records them).
bool may_change_on_resume(const std::string& key) {
  return key == "ddpg.actor_learning_rate" || key == "ddpg.critic_learning_rate" ||
         key == "rnd.learning_rate";
}

std::string fingerprint_difference(std::string_view written, std::string_view current) {
  const auto written_fields = fingerprint_fields(written);
  const auto current_fields = fingerprint_fields(current);
  std::vector<std::string> keys;
  for (const auto& [key, value] : current_fields)
    if (field_value(written_fields, key) != value && !may_change_on_resume(key))
      keys.push_back(key);
  for (const auto& [key, value] : written_fields)
    if (field_value(current_fields, key) == "(absent)") keys.push_back(key);
  if (keys.empty()) return "";
  std::string was = "written for ", is = "this run has ";
  for (std::size_t i = 0; i < keys.size(); ++i) {
    const char* separator = i == 0 ? "" : ", ";
    was += separator + keys[i] + "=" + field_value(written_fields, keys[i]);
    is += separator + keys[i] + "=" + field_value(current_fields, keys[i]);
  }
  return was + "; " + is;
}

}  // namespace

// ---------------------------------------------------------------------------------------------
// Fingerprint and checksum
// ---------------------------------------------------------------------------------------------

std::string resume_fingerprint(const TrainerSettings& s, const GoalEnvSpec& env_spec,
                               int process_count, int rank) {
  std::string text;
  auto field = [&](const char* key, const std::string& value) {
    text += key;
    text += '=';
    text += value;
    text += '\n';
  };
  auto integer = [&](const char* key, long long value) { field(key, std::to_string(value)); };
  field("env.id", env_spec.id);
  integer("env.observation_size", env_spec.observation_size);
  integer("env.goal_size", env_spec.goal_size);
  integer("env.action_size", env_spec.action_size);
  integer("env.max_episode_steps", env_spec.max_episode_steps);
  integer("processes", process_count);
  integer("rank", rank);
  integer("workers", s.workers);
  integer("rollouts_per_worker", s.rollouts_per_worker);
  integer("cycles_per_epoch", s.cycles_per_epoch);
  integer("updates_per_cycle", s.updates_per_cycle);
  integer("batch_size", s.batch_size);
  integer("buffer_transitions", s.buffer_transitions);
  field("overwrite", overwrite_name(s.overwrite));
  integer("replay_k", s.replay_k);
  field("noise_eps", exact_number(s.noise_eps));
  field("random_eps", exact_number(s.random_eps));
  field("reset_rejection_threshold",
        s.reset_rejection_threshold ? exact_number(*s.reset_rejection_threshold) : "none");
  field("weighting", std::string(weighting_mode_name(s.weighting)));
  field("weighting.bias", exact_number(s.weighting_parameters.bias));
  field("weighting.min", exact_number(s.weighting_parameters.min));
  field("weighting.max", exact_number(s.weighting_parameters.max));
  field("weighting.std_epsilon", exact_number(s.weighting_parameters.std_epsilon));
  integer("rnd.hidden_size", s.rnd.hidden_size);
  field("rnd.learning_rate", exact_number(s.rnd.learning_rate));
  integer("ddpg.hidden_size", s.ddpg.hidden_size);
  integer("ddpg.hidden_layers", s.ddpg.hidden_layers);
  field("ddpg.actor_learning_rate", exact_number(s.ddpg.actor_learning_rate));
  field("ddpg.critic_learning_rate", exact_number(s.ddpg.critic_learning_rate));
  field("ddpg.gamma", exact_number(s.ddpg.gamma));
  field("ddpg.tau", exact_number(s.ddpg.tau));
  field("ddpg.action_l2", exact_number(s.ddpg.action_l2));
  field("seed", std::to_string(s.seed));
  return text;
}

std::string resume_fingerprint(const Trainer& trainer) {
  return resume_fingerprint(trainer.settings(), trainer.env_spec(), trainer.process_count(),
                            trainer.rank());
}

std::uint64_t fnv1a_64(std::string_view bytes, std::uint64_t hash) {
  for (const char byte : bytes) {
    hash ^= std::uint8_t(byte);
    hash *= 0x100000001b3ull;
  }
  return hash;
}

// ---------------------------------------------------------------------------------------------
// Writing
// ---------------------------------------------------------------------------------------------

void write_checkpoint(const std::string& path, const Trainer& trainer, bool with_buffers) {
  const std::string fingerprint = resume_fingerprint(trainer);
  // The writer remembers a failed write (a full disk, a file-size limit) and commit() reports
  // it, "cannot write checkpoint 'PATH': <strerror>", so the writes below need no checks.
  io::AtomicFileWriter file(path, "checkpoint");

  // Header; the payload size is patched in once the payload is written.
  std::string header(kCheckpointMagic);
  append_little_endian(header, kCheckpointFormatVersion, 4);
  append_little_endian(header, fingerprint.size(), 8);
  header += fingerprint;
  const long payload_size_offset = long(header.size());
  append_little_endian(header, 0, 8);
  std::fwrite(header.data(), 1, header.size(), file.file());

  // Payload, hashed on its way (after the fingerprint), then the checksum.
  // A short write makes the state records throw their own messages, which name no file:
  // commit() reports it as this checkpoint's, with the write's errno.
  HashingFileBuffer payload(file.file(), fnv1a_64(fingerprint));
  std::ostream payload_stream(&payload);
  try {
    trainer.save(payload_stream, with_buffers);
  } catch (const std::exception&) {
    if (file.write_error() == 0) throw;
  }
  if (!payload_stream && file.write_error() == 0) fail(path, "writing the state failed");
  std::string trailer;
  append_little_endian(trailer, payload.hash(), 8);
  std::fwrite(trailer.data(), 1, trailer.size(), file.file());
  std::string payload_size;
  append_little_endian(payload_size, payload.bytes(), 8);
  if (std::fseek(file.file(), payload_size_offset, SEEK_SET) != 0 && file.write_error() == 0)
    fail(path, "cannot seek back to the payload size: " + system_error_text());
  std::fwrite(payload_size.data(), 1, payload_size.size(), file.file());

  // Onto the disk, then into place (io/atomic_file_writer.h).
  file.commit();
}

// ---------------------------------------------------------------------------------------------
// Reading
// ---------------------------------------------------------------------------------------------

void read_checkpoint(const std::string& path, Trainer& trainer) {
  // The whole file into memory.
  std::error_code error;
  const auto status = std::filesystem::status(path, error);
  if (!std::filesystem::exists(status)) fail(path, "no such file");
  if (!std::filesystem::is_regular_file(status)) fail(path, "not a regular file");
  std::ifstream file(path, std::ios::binary);
  if (!file) fail(path, "cannot open: " + system_error_text());
  const auto file_size = std::filesystem::file_size(path, error);
  if (error) fail(path, "cannot read its size: " + error.message());
  std::string bytes(file_size, '\0');
  file.read(bytes.data(), std::streamsize(bytes.size()));
  if (std::size_t(file.gcount()) != bytes.size() ||
      file.peek() != std::ifstream::traits_type::eof())
    fail(path, "the file changed while it was read");

  // Header: magic, version, fingerprint, payload size.
  std::size_t position = 0;
  auto take = [&](std::uint64_t size, const char* what) {
    if (size > bytes.size() - position)
      fail(path, std::string("truncated: ") + what + " needs " + std::to_string(size) +
                     " bytes at offset " + std::to_string(position) + ", the file has " +
                     std::to_string(bytes.size()) + " bytes");
    const std::string_view part(bytes.data() + position, std::size_t(size));
    position += std::size_t(size);
    return part;
  };
  const std::size_t magic_size = std::min(bytes.size(), kCheckpointMagic.size());
  if (std::string_view(bytes.data(), magic_size) != kCheckpointMagic.substr(0, magic_size))
    fail(path, "not a checkpoint (bad magic)");
  take(kCheckpointMagic.size(), "the magic");
  const auto version = std::uint32_t(parse_little_endian(take(4, "the version").data(), 4));
  if (version != kCheckpointFormatVersion)
    fail(path, "unsupported format version " + std::to_string(version) + " (this build reads " +
                   std::to_string(kCheckpointFormatVersion) + ")");
  const std::uint64_t fingerprint_size =
      parse_little_endian(take(8, "the fingerprint size").data(), 8);
  const std::string_view fingerprint = take(fingerprint_size, "the fingerprint");
  const std::uint64_t payload_size = parse_little_endian(take(8, "the payload size").data(), 8);
  const std::string_view payload = take(payload_size, "the payload");
  const std::uint64_t stored_checksum = parse_little_endian(take(8, "the checksum").data(), 8);
  if (position != bytes.size())
    fail(path, "corrupted: " + std::to_string(bytes.size() - position) +
                   " unexpected bytes after the checksum");

  // Integrity, then whether it is this run's.
  const std::uint64_t checksum = fnv1a_64(payload, fnv1a_64(fingerprint));
  if (checksum != stored_checksum) fail(path, "corrupted (checksum mismatch)");
  const std::string difference = fingerprint_difference(fingerprint, resume_fingerprint(trainer));
  if (!difference.empty()) fail(path, "mismatched run: " + difference);

  // The state, rolled back from a snapshot if the trainer rejects it.
  std::stringstream snapshot;
  trainer.save(snapshot, /*with_buffers=*/true);
  MemoryBuffer payload_buffer(payload);
  std::istream payload_stream(&payload_buffer);
  try {
    trainer.load(payload_stream);
    if (payload_buffer.remaining() != 0)
      throw std::runtime_error(std::to_string(payload_buffer.remaining()) +
                               " bytes of the state record were left unread");
  } catch (const std::exception& load_error) {
    trainer.load(snapshot);
    fail(path, std::string("the state does not fit this trainer: ") + load_error.what());
  }
}

}  // namespace nsr::rl
