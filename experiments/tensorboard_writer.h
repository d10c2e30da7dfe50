#pragma once
// TensorBoard event files with scalar summaries, written without protobuf or TensorFlow.
//
// An event file (events.out.tfevents.<unix time>.<hostname>) is a sequence of TFRecords:
//   uint64 length (little-endian), uint32 masked CRC-32C of those 8 bytes,
//   `length` bytes of data, uint32 masked CRC-32C of the data,
// where mask(crc) = ((crc >> 15) | (crc << 17)) + 0xa282ead8 (mod 2^32). Each record's data is a
// serialised tensorflow.Event, encoded here by hand (canonical proto3: zero scalars omitted):
//   Event   { double wall_time = 1; int64 step = 2;
//             oneof what { string file_version = 3; Summary summary = 5; } }
//   Summary { repeated Value value = 1; }
//   Value   { string tag = 1; float simple_value = 2; }   // simple_value: always written
// The first record is the event with file_version "brain.Event:2" (step 0).
//
// Resume: a resumed run opens a NEW event file in the same folder (the old one is left as it
// is); TensorBoard reads all event files of a folder, in name order (= creation order), as one
// run, so the curves continue. Scalars that the killed run logged after its checkpoint are in
// the old file at the steps the resumed run logs again; when steps go back TensorBoard drops
// the earlier data at those steps (its "purge orphaned data" behaviour), so it shows the
// resumed run's values. read_tensorboard_scalars(folder) returns both.

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace nsr::experiments {

// ---------------------------------------------------------------------------------------------
// CRC-32C and TFRecord framing
// ---------------------------------------------------------------------------------------------

// CRC-32C (Castagnoli, reflected polynomial 0x82F63B78, init and final xor 0xFFFFFFFF) of
// `bytes`; crc32c("123456789") == 0xE3069283.
std::uint32_t crc32c(std::string_view bytes);
// The masked CRC that TFRecords store: ((crc >> 15) | (crc << 17)) + 0xa282ead8.
std::uint32_t mask_crc32c(std::uint32_t crc);
// One TFRecord holding `data`: length, its masked CRC, data, its masked CRC.
std::string encode_tfrecord(std::string_view data);

// ---------------------------------------------------------------------------------------------
// Writing
// ---------------------------------------------------------------------------------------------

// The current wall time, in seconds since the Unix epoch (for wall_time_s arguments).
double unix_time_s();

// One event file, open for writing.
class TensorBoardWriter {
 public:
  // Creates `folder` (and parents) if needed and a new event file in it,
  // events.out.tfevents.<unix time>.<hostname> (".1", ".2", ... appended when that name is
  // taken), and writes the file_version record. Throws std::runtime_error naming the file or
  // folder when it cannot be created.
  explicit TensorBoardWriter(const std::filesystem::path& folder);
  // Flushes (errors ignored) and closes the file.
  ~TensorBoardWriter();
  TensorBoardWriter(const TensorBoardWriter&) = delete;
  TensorBoardWriter& operator=(const TensorBoardWriter&) = delete;

  // Appends one event holding one scalar. Buffered: call flush() to make it visible.
  // Throws std::runtime_error naming the file after a failed flush.
  void add_scalar(const std::string& tag, float value, std::int64_t step, double wall_time_s);
  // Appends one event holding several scalars of the same step (one Summary with several
  // values). Throws std::runtime_error naming the file when writing fails.
  void add_scalars(const std::vector<std::pair<std::string, float>>& tagged_values,
                   std::int64_t step, double wall_time_s);
  // Writes buffered records to the file. Throws std::runtime_error "FILE: write failed:
  // <strerror>" on failure (a full disk, a file-size limit); the file is then cut back to its
  // last complete record, as it was after the previous flush, and the writer takes no more.
  void flush();

  // The event file.
  const std::filesystem::path& path() const { return path_; }

 private:
  // Frames `event` as a TFRecord and writes it (buffered).
  void write_event(const std::string& event);

  std::filesystem::path path_;  // the event file
  std::FILE* file_ = nullptr;   // open on path_, unbuffered (pending_ is the buffer)
  std::string pending_;         // framed records not written yet
  std::int64_t size_ = 0;       // bytes in the file after the last good flush
  bool failed_ = false;         // a write failed: the file was cut back, no more writes
};

// ---------------------------------------------------------------------------------------------
// Encoding (exposed for tests)
// ---------------------------------------------------------------------------------------------

// The serialised Event { wall_time, step, file_version }.
std::string encode_file_version_event(const std::string& file_version, double wall_time_s);
// The serialised Event { wall_time, step, summary { value { tag, simple_value } ... } }.
std::string encode_scalars_event(const std::vector<std::pair<std::string, float>>& tagged_values,
                                 std::int64_t step, double wall_time_s);

// ---------------------------------------------------------------------------------------------
// Reading (tests, plots)
// ---------------------------------------------------------------------------------------------

// One scalar of an event file.
struct TensorBoardScalar {
  std::string tag;
  std::int64_t step = 0;
  float value = 0.0f;
  double wall_time_s = 0.0;
};

// The simple_value scalars of an event file, in file order; when `path` is a folder, of all
// its files whose names contain ".tfevents." in name order. Every record's CRCs are checked and
// every Event parsed (unknown fields skipped; values without simple_value ignored); an
// incomplete last record (a killed writer) is ignored. Throws std::runtime_error
// "FILE: record N at byte B: what is wrong" on corruption, or naming the file when it cannot be
// read.
std::vector<TensorBoardScalar> read_tensorboard_scalars(const std::filesystem::path& path);

}  // namespace nsr::experiments
