// TensorBoard event files with scalar summaries (see tensorboard_writer.h).

#include "experiments/tensorboard_writer.h"

#include <unistd.h>

#include <algorithm>
#include <array>
#include <bit>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstring>
#include <fstream>
#include <iterator>
#include <stdexcept>
#include <system_error>

namespace nsr::experiments {
namespace {

constexpr std::uint32_t kCrc32cPolynomial = 0x82F63B78u;  // Castagnoli, reflected
constexpr std::uint32_t kCrcMaskDelta = 0xa282ead8u;      // of TFRecord's masked CRCs
constexpr char kFileVersion[] = "brain.Event:2";          // the first record's file_version

// ---------------------------------------------------------------------------------------------
// CRC-32C table
// ---------------------------------------------------------------------------------------------

// crc32c_table()[b]: the CRC register after shifting the byte b through it.
const std::array<std::uint32_t, 256>& crc32c_table() {
  static const std::array<std::uint32_t, 256> table = [] {
    std::array<std::uint32_t, 256> entries{};
    for (std::uint32_t byte = 0; byte < 256; ++byte) {
      std::uint32_t crc = byte;
      for (int bit = 0; bit < 8; ++bit) crc = (crc >> 1) ^ ((crc & 1u) ? kCrc32cPolynomial : 0u);
      entries[byte] = crc;
    }
    return entries;
  }();
  return table;
}

// ---------------------------------------------------------------------------------------------
// Protobuf encoding (the few wire types the events use)
// ---------------------------------------------------------------------------------------------

// Wire types of protobuf.
enum WireType : std::uint32_t { kVarint = 0, kFixed64 = 1, kLengthDelimited = 2, kFixed32 = 5 };

// Appends `value` as a base-128 varint.
void put_varint(std::string& out, std::uint64_t value) {
  while (value >= 0x80) {
    out += char((value & 0x7F) | 0x80);
    value >>= 7;
  }
  out += char(value);
}

// Appends the key of field `field` with wire type `type`.
void put_key(std::string& out, std::uint32_t field, WireType type) {
  put_varint(out, (std::uint64_t(field) << 3) | type);
}

// Appends `value` as `bytes` little-endian bytes.
void put_little_endian(std::string& out, std::uint64_t value, int bytes) {
  for (int k = 0; k < bytes; ++k) out += char((value >> (8 * k)) & 0xFF);
}

// Appends a length-delimited field (string, bytes or sub-message).
void put_bytes(std::string& out, std::uint32_t field, std::string_view bytes) {
  put_key(out, field, kLengthDelimited);
  put_varint(out, bytes.size());
  out.append(bytes);
}

// Appends Event.wall_time (1) and Event.step (2), each omitted when zero (canonical proto3).
void put_event_time(std::string& out, double wall_time_s, std::int64_t step) {
  if (wall_time_s != 0.0 || std::signbit(wall_time_s)) {
    put_key(out, 1, kFixed64);
    put_little_endian(out, std::bit_cast<std::uint64_t>(wall_time_s), 8);
  }
  if (step != 0) {
    put_key(out, 2, kVarint);
    put_varint(out, std::uint64_t(step));  // negative steps: 10-byte two's complement
  }
}

// ---------------------------------------------------------------------------------------------
// Protobuf decoding
// ---------------------------------------------------------------------------------------------

// A malformed message (the reader adds the file and record).
struct DecodeError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

// Reads the fields of one serialised message.
class ProtoReader {
 public:
  explicit ProtoReader(std::string_view data) : data_(data) {}

  // Whether all fields have been read.
  bool done() const { return position_ == data_.size(); }
  // The next key: field number and wire type.
  std::pair<std::uint32_t, std::uint32_t> key() {
    const std::uint64_t key = varint();
    if ((key >> 3) == 0 || (key >> 3) > 0x1FFFFFFF) throw DecodeError("bad field number");
    return {std::uint32_t(key >> 3), std::uint32_t(key & 7)};
  }
  // A varint value.
  std::uint64_t varint() {
    std::uint64_t value = 0;
    for (int shift = 0; shift < 64; shift += 7) {
      if (position_ == data_.size()) throw DecodeError("truncated varint");
      const auto byte = std::uint8_t(data_[position_++]);
      value |= std::uint64_t(byte & 0x7F) << shift;
      if (!(byte & 0x80)) return value;
    }
    throw DecodeError("varint longer than 10 bytes");
  }
  // A fixed-size little-endian value of `bytes` bytes.
  std::uint64_t fixed(int bytes) {
    if (data_.size() - position_ < std::size_t(bytes)) throw DecodeError("truncated fixed field");
    std::uint64_t value = 0;
    for (int k = 0; k < bytes; ++k)
      value |= std::uint64_t(std::uint8_t(data_[position_++])) << (8 * k);
    return value;
  }
  // A length-delimited value.
  std::string_view bytes() {
    const std::uint64_t length = varint();
    if (length > data_.size() - position_) throw DecodeError("truncated length-delimited field");
    const std::string_view value = data_.substr(position_, length);
    position_ += length;
    return value;
  }
  // Skips a value of wire type `type`.
  void skip(std::uint32_t type) {
    switch (type) {
      case kVarint:
        varint();
        return;
      case kFixed64:
        fixed(8);
        return;
      case kLengthDelimited:
        bytes();
        return;
      case kFixed32:
        fixed(4);
        return;
      default:
        throw DecodeError("unsupported wire type " + std::to_string(type));
    }
  }
  // Throws unless `type` is `expected` (for field `name`).
  static void expect(std::uint32_t type, WireType expected, const char* name) {
    if (type != expected) throw DecodeError(std::string("wrong wire type for ") + name);
  }

 private:
  std::string_view data_;
  std::size_t position_ = 0;
};

// Appends the scalars of one serialised Summary.Value (a simple_value only).
void decode_value(std::string_view data, std::int64_t step, double wall_time_s,
                  std::vector<TensorBoardScalar>& scalars) {
  ProtoReader reader(data);
  TensorBoardScalar scalar{"", step, 0.0f, wall_time_s};
  bool has_value = false;
  while (!reader.done()) {
    const auto [field, type] = reader.key();
    if (field == 1) {
      ProtoReader::expect(type, kLengthDelimited, "Value.tag");
      scalar.tag = std::string(reader.bytes());
    } else if (field == 2) {
      ProtoReader::expect(type, kFixed32, "Value.simple_value");
      scalar.value = std::bit_cast<float>(std::uint32_t(reader.fixed(4)));
      has_value = true;
    } else {
      reader.skip(type);
    }
  }
  if (has_value) scalars.push_back(std::move(scalar));
}

// Appends the scalars of one serialised Event.
void decode_event(std::string_view data, std::vector<TensorBoardScalar>& scalars) {
  ProtoReader reader(data);
  double wall_time_s = 0.0;
  std::int64_t step = 0;
  std::vector<std::string_view> summaries;  // decoded once wall_time and step are known
  while (!reader.done()) {
    const auto [field, type] = reader.key();
    if (field == 1) {
      ProtoReader::expect(type, kFixed64, "Event.wall_time");
      wall_time_s = std::bit_cast<double>(reader.fixed(8));
    } else if (field == 2) {
      ProtoReader::expect(type, kVarint, "Event.step");
      step = std::int64_t(reader.varint());
    } else if (field == 5) {
      ProtoReader::expect(type, kLengthDelimited, "Event.summary");
      summaries.push_back(reader.bytes());
    } else {
      reader.skip(type);
    }
  }
  for (const std::string_view summary : summaries) {
    ProtoReader values(summary);
    while (!values.done()) {
      const auto [field, type] = values.key();
      if (field == 1) {
        ProtoReader::expect(type, kLengthDelimited, "Summary.value");
        decode_value(values.bytes(), step, wall_time_s, scalars);
      } else {
        values.skip(type);
      }
    }
  }
}

// The little-endian value of `bytes` bytes at `data`.
std::uint64_t little_endian(const char* data, int bytes) {
  std::uint64_t value = 0;
  for (int k = 0; k < bytes; ++k) value |= std::uint64_t(std::uint8_t(data[k])) << (8 * k);
  return value;
}

// Appends the scalars of one event file.
void read_event_file(const std::filesystem::path& path, std::vector<TensorBoardScalar>& scalars) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::runtime_error(path.string() + ": cannot open for reading");
  const std::string content((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  if (in.bad()) throw std::runtime_error(path.string() + ": read failed");

  std::size_t position = 0;
  for (int record = 0; content.size() - position >= 12; ++record) {
    const auto fail = [&](const std::string& what) {
      return std::runtime_error(path.string() + ": record " + std::to_string(record) + " at byte " +
                                std::to_string(position) + ": " + what);
    };
    const char* header = content.data() + position;
    const std::uint64_t length = little_endian(header, 8);
    if (mask_crc32c(crc32c({header, 8})) != std::uint32_t(little_endian(header + 8, 4))) {
      throw fail("length CRC mismatch");
    }
    if (length > content.size() - position - 12 || content.size() - position - 12 - length < 4) {
      return;  // an incomplete last record: the writer was killed while writing it
    }
    const std::string_view data(header + 12, length);
    if (mask_crc32c(crc32c(data)) != std::uint32_t(little_endian(header + 12 + length, 4))) {
      throw fail("data CRC mismatch");
    }
    try {
      decode_event(data, scalars);
    } catch (const DecodeError& e) {
      throw fail(std::string("malformed Event: ") + e.what());
    }
    position += 12 + length + 4;
  }
}

// This machine's name for event file names ("localhost" when unknown).
std::string host_name() {
  char name[256] = {};
  if (::gethostname(name, sizeof name - 1) != 0 || name[0] == '\0') return "localhost";
  std::string host(name);
  std::replace(host.begin(), host.end(), '/', '_');  // never a path separator
  return host;
}

}  // namespace

// ---------------------------------------------------------------------------------------------
// CRC-32C and framing
// ---------------------------------------------------------------------------------------------

std::uint32_t crc32c(std::string_view bytes) {
  const std::array<std::uint32_t, 256>& table = crc32c_table();
  std::uint32_t crc = 0xFFFFFFFFu;
  for (const char byte : bytes) crc = (crc >> 8) ^ table[(crc ^ std::uint8_t(byte)) & 0xFFu];
  return crc ^ 0xFFFFFFFFu;
}

std::uint32_t mask_crc32c(std::uint32_t crc) { return ((crc >> 15) | (crc << 17)) + kCrcMaskDelta; }

std::string encode_tfrecord(std::string_view data) {
  std::string record;
  record.reserve(data.size() + 16);
  put_little_endian(record, data.size(), 8);
  put_little_endian(record, mask_crc32c(crc32c(record)), 4);
  record.append(data);
  put_little_endian(record, mask_crc32c(crc32c(data)), 4);
  return record;
}

// ---------------------------------------------------------------------------------------------
// Encoding
// ---------------------------------------------------------------------------------------------

std::string encode_file_version_event(const std::string& file_version, double wall_time_s) {
  std::string event;
  put_event_time(event, wall_time_s, 0);
  put_bytes(event, 3, file_version);
  return event;
}

std::string encode_scalars_event(const std::vector<std::pair<std::string, float>>& tagged_values,
                                 std::int64_t step, double wall_time_s) {
  std::string summary;
  for (const auto& [tag, value] : tagged_values) {
    std::string encoded_value;
    put_bytes(encoded_value, 1, tag);
    put_key(encoded_value, 2, kFixed32);  // in a oneof: written even when zero
    put_little_endian(encoded_value, std::bit_cast<std::uint32_t>(value), 4);
    put_bytes(summary, 1, encoded_value);
  }
  std::string event;
  put_event_time(event, wall_time_s, step);
  put_bytes(event, 5, summary);
  return event;
}

// ---------------------------------------------------------------------------------------------
// TensorBoardWriter
// ---------------------------------------------------------------------------------------------

double unix_time_s() {
  const auto since_epoch = std::chrono::system_clock::now().time_since_epoch();
  return std::chrono::duration<double>(since_epoch).count();
}

TensorBoardWriter::TensorBoardWriter(const std::filesystem::path& folder) {
  std::error_code ec;
  std::filesystem::create_directories(folder, ec);
  if (ec) throw std::runtime_error(folder.string() + ": cannot create folder: " + ec.message());

  const double now_s = unix_time_s();
  const std::string base =
      "events.out.tfevents." + std::to_string(std::int64_t(now_s)) + "." + host_name();
  for (int attempt = 0; attempt < 1000 && !file_; ++attempt) {
    path_ = folder / (attempt == 0 ? base : base + "." + std::to_string(attempt));
    file_ = std::fopen(path_.c_str(), "wbx");  // exclusive: never another writer's file
    if (!file_ && errno != EEXIST) {
      throw std::runtime_error(path_.string() + ": cannot create: " + std::strerror(errno));
    }
  }
  if (!file_) throw std::runtime_error(folder.string() + ": cannot create an event file");
  std::setvbuf(file_, nullptr, _IONBF, 0);  // pending_ buffers, so a failure leaves nothing behind
  write_event(encode_file_version_event(kFileVersion, now_s));
  flush();
}

TensorBoardWriter::~TensorBoardWriter() {
  if (!file_) return;
  try {
    flush();
  } catch (const std::exception&) {
    // Nothing to report from a destructor; the file ends with its last complete record.
  }
  std::fclose(file_);
}

void TensorBoardWriter::add_scalar(const std::string& tag, float value, std::int64_t step,
                                   double wall_time_s) {
  write_event(encode_scalars_event({{tag, value}}, step, wall_time_s));
}

void TensorBoardWriter::add_scalars(const std::vector<std::pair<std::string, float>>& tagged_values,
                                    std::int64_t step, double wall_time_s) {
  write_event(encode_scalars_event(tagged_values, step, wall_time_s));
}

void TensorBoardWriter::flush() {
  if (failed_) throw std::runtime_error(path_.string() + ": an earlier write failed");
  if (pending_.empty()) return;
  if (std::fwrite(pending_.data(), 1, pending_.size(), file_) != pending_.size() ||
      std::fflush(file_) != 0) {
    const int error = errno;
    failed_ = true;
    // Cut the torn records off: the file ends with the last complete record again.
    if (::ftruncate(::fileno(file_), off_t(size_)) != 0) {
      // Nothing more to do: readers ignore an incomplete last record.
    }
    pending_.clear();
    throw std::runtime_error(path_.string() + ": write failed: " + std::strerror(error));
  }
  size_ += std::int64_t(pending_.size());
  pending_.clear();
}

void TensorBoardWriter::write_event(const std::string& event) {
  if (failed_) throw std::runtime_error(path_.string() + ": an earlier write failed");
  pending_ += encode_tfrecord(event);
}

// ---------------------------------------------------------------------------------------------
// Reading
// ---------------------------------------------------------------------------------------------

std::vector<TensorBoardScalar> read_tensorboard_scalars(const std::filesystem::path& path) {
  std::vector<TensorBoardScalar> scalars;
  std::error_code ec;
  if (!std::filesystem::is_directory(path, ec)) {
    read_event_file(path, scalars);
    return scalars;
  }
  std::vector<std::filesystem::path> files;
  for (const auto& entry : std::filesystem::directory_iterator(path, ec)) {
    if (entry.is_regular_file() &&
        entry.path().filename().string().find(".tfevents.") != std::string::npos) {
      files.push_back(entry.path());
    }
  }
  if (ec) throw std::runtime_error(path.string() + ": cannot list folder: " + ec.message());
  std::sort(files.begin(), files.end());
  for (const auto& file : files) read_event_file(file, scalars);
  return scalars;
}

}  // namespace nsr::experiments
