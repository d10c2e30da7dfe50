// Tests of the TensorBoard event writer: CRC-32C test vectors, the TFRecord framing and the
// hand-encoded Event bytes against the TFRecord and tensorflow.Event (proto3) encodings, a written
// file read back, resume (a second file in the folder), and corruption detected.

#include "experiments/tensorboard_writer.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <bit>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <random>
#include <regex>
#include <stdexcept>
#include <string>
#include <vector>

namespace nsr::experiments {
namespace {

// ---------------------------------------------------------------------------------------------
// Helpers
// ---------------------------------------------------------------------------------------------

// A string of the given bytes.
std::string bytes_of(std::initializer_list<int> bytes) {
  std::string text;
  for (const int byte : bytes) text += char(byte);
  return text;
}

// `value` as `count` little-endian bytes.
std::string little_endian_bytes(std::uint64_t value, int count) {
  std::string text;
  for (int k = 0; k < count; ++k) text += char((value >> (8 * k)) & 0xFF);
  return text;
}

// CRC-32C bit by bit, straight from the definition (an independent check of the table).
std::uint32_t bitwise_crc32c(const std::string& bytes) {
  std::uint32_t crc = 0xFFFFFFFFu;
  for (const char byte : bytes) {
    crc ^= std::uint8_t(byte);
    for (int bit = 0; bit < 8; ++bit) crc = (crc & 1u) ? (crc >> 1) ^ 0x82F63B78u : crc >> 1;
  }
  return ~crc;
}

// The whole content of `path`.
std::string file_bytes(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
}

// Replaces `path` by `bytes`.
void write_bytes(const std::filesystem::path& path, const std::string& bytes) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out << bytes;
}

// The message of the std::runtime_error that `action` throws.
template <typename Action>
std::string runtime_error_of(Action action) {
  try {
    action();
  } catch (const std::runtime_error& e) {
    return e.what();
  }
  ADD_FAILURE() << "no std::runtime_error";
  return {};
}

// A fresh folder per test, removed afterwards.
class TensorBoardWriterTest : public ::testing::Test {
 protected:
  void SetUp() override {
    folder_ = std::filesystem::temp_directory_path() /
              ("tensorboard_writer_test_" + std::to_string(::getpid()) + "_" +
               ::testing::UnitTest::GetInstance()->current_test_info()->name());
    std::filesystem::remove_all(folder_);
  }
  void TearDown() override { std::filesystem::remove_all(folder_); }

  // Writes an event file with the scalars of steps 0, 1, 2 and returns its path.
  std::filesystem::path write_three_steps() {
    TensorBoardWriter writer(folder_);
    for (int step = 0; step < 3; ++step) {
      writer.add_scalar("train/loss", 0.5f * step, step, 1000.0 + step);
    }
    writer.flush();
    return writer.path();
  }

  std::filesystem::path folder_;  // of this test (the writer creates it)
};

// ---------------------------------------------------------------------------------------------
// CRC-32C
// ---------------------------------------------------------------------------------------------

TEST(Crc32cTest, KnownTestVectors) {
  EXPECT_EQ(crc32c("123456789"), 0xE3069283u);  // the check value of CRC-32C
  EXPECT_EQ(crc32c(""), 0u);
  // RFC 3720 (iSCSI), appendix B.4.
  EXPECT_EQ(crc32c(std::string(32, '\0')), 0x8A9136AAu);
  EXPECT_EQ(crc32c(std::string(32, '\xFF')), 0x62A8AB43u);
  std::string ascending, descending;
  for (int k = 0; k < 32; ++k) {
    ascending += char(k);
    descending += char(31 - k);
  }
  EXPECT_EQ(crc32c(ascending), 0x46DD794Eu);
  EXPECT_EQ(crc32c(descending), 0x113FDB5Cu);
}

TEST(Crc32cTest, TableMatchesTheBitwiseDefinition) {
  std::mt19937 random(7);
  for (int length = 0; length < 300; length += 7) {
    std::string bytes;
    for (int k = 0; k < length; ++k) bytes += char(random() & 0xFF);
    EXPECT_EQ(crc32c(bytes), bitwise_crc32c(bytes)) << "length " << length;
  }
}

TEST(Crc32cTest, MaskRotatesRightBy15AndAddsTheDelta) {
  EXPECT_EQ(mask_crc32c(0), 0xa282ead8u);
  EXPECT_EQ(mask_crc32c(1), 0x00020000u + 0xa282ead8u);  // bit 0 rotates to bit 17
  EXPECT_EQ(mask_crc32c(0x8000u), 1u + 0xa282ead8u);     // bit 15 rotates to bit 0
  EXPECT_EQ(mask_crc32c(0xE3069283u), 0xC78AB0E5u);      // wraps around modulo 2^32
}

// ---------------------------------------------------------------------------------------------
// Framing and encoding
// ---------------------------------------------------------------------------------------------

TEST(TfRecordTest, FramingOfTinyRecords) {
  // An empty record: 8 zero length bytes, their masked CRC, no data, mask(crc32c("")) = mask(0).
  const std::string empty = encode_tfrecord("");
  const std::string zero_length(8, '\0');
  EXPECT_EQ(empty, zero_length + little_endian_bytes(mask_crc32c(bitwise_crc32c(zero_length)), 4) +
                       bytes_of({0xd8, 0xea, 0x82, 0xa2}));
  EXPECT_EQ(empty.size(), 16u);
  // "abc": length 3, then the data and its masked CRC.
  const std::string length = little_endian_bytes(3, 8);
  EXPECT_EQ(encode_tfrecord("abc"),
            length + little_endian_bytes(mask_crc32c(bitwise_crc32c(length)), 4) + "abc" +
                little_endian_bytes(mask_crc32c(bitwise_crc32c("abc")), 4));
}

TEST(TfRecordTest, FileVersionEventBytes) {
  // Event { wall_time (field 1, fixed64) = 2.0; file_version (field 3, bytes) }, step 0 omitted.
  EXPECT_EQ(encode_file_version_event("brain.Event:2", 2.0),
            bytes_of({0x09, 0, 0, 0, 0, 0, 0, 0, 0x40, 0x1A, 13}) + "brain.Event:2");
  // Its record starts like every TensorFlow event file: length 24, masked CRC a3 7f 4b 22.
  EXPECT_EQ(encode_tfrecord(encode_file_version_event("brain.Event:2", 1.5e9)).substr(0, 12),
            bytes_of({0x18, 0, 0, 0, 0, 0, 0, 0, 0xa3, 0x7f, 0x4b, 0x22}));
}

TEST(TfRecordTest, ScalarEventBytes) {
  // Event { wall_time = 2.0; step (field 2, varint) = 7;
  //         summary (field 5) { value (field 1) { tag (1) = "loss"; simple_value (2) = 1.5f } } }
  const std::string value = bytes_of({0x0A, 4}) + "loss" + bytes_of({0x15, 0, 0, 0xC0, 0x3F});
  const std::string summary = bytes_of({0x0A, int(value.size())}) + value;
  EXPECT_EQ(
      encode_scalars_event({{"loss", 1.5f}}, 7, 2.0),
      bytes_of({0x09, 0, 0, 0, 0, 0, 0, 0, 0x40, 0x10, 7, 0x2A, int(summary.size())}) + summary);
  // A zero value is still written (simple_value is in a oneof); step 300 is a 2-byte varint.
  const std::string zero = bytes_of({0x0A, 1}) + "z" + bytes_of({0x15, 0, 0, 0, 0});
  EXPECT_EQ(
      encode_scalars_event({{"z", 0.0f}}, 300, 0.0),
      bytes_of({0x10, 0xAC, 0x02, 0x2A, int(zero.size()) + 2, 0x0A, int(zero.size())}) + zero);
}

TEST(TfRecordTest, MatchesRecordsWrittenWithProtobuf) {
  // Three records that protobuf-generated code wrote (the expected event file of the
  // tensorboard_logger project's tests: wall time 256.5, v/1 = 1.5 at step 1, v/22 = 16 at 2).
  const std::string file_version =
      bytes_of({0x18, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0xa3, 0x7f, 0x4b, 0x22, 0x09, 0x00,
                0x00, 0x00, 0x00, 0x00, 0x08, 0x70, 0x40, 0x1a, 0x0d, 0x62, 0x72, 0x61, 0x69, 0x6e,
                0x2e, 0x45, 0x76, 0x65, 0x6e, 0x74, 0x3a, 0x32, 0xbc, 0x98, 0x21, 0x2b});
  const std::string v1 =
      bytes_of({0x19, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x8b, 0xf1, 0x08, 0x28, 0x09, 0x00,
                0x00, 0x00, 0x00, 0x00, 0x08, 0x70, 0x40, 0x10, 0x01, 0x2a, 0x0c, 0x0a, 0x0a, 0x0a,
                0x03, 0x76, 0x2f, 0x31, 0x15, 0x00, 0x00, 0xc0, 0x3f, 0x2c, 0xec, 0xc0, 0x87});
  const std::string v22 = bytes_of(
      {0x1a, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x12, 0x9b, 0xd8, 0x2d, 0x09, 0x00,
       0x00, 0x00, 0x00, 0x00, 0x08, 0x70, 0x40, 0x10, 0x02, 0x2a, 0x0d, 0x0a, 0x0b, 0x0a,
       0x04, 0x76, 0x2f, 0x32, 0x32, 0x15, 0x00, 0x00, 0x80, 0x41, 0x8f, 0xa3, 0xb6, 0x88});
  EXPECT_EQ(encode_tfrecord(encode_file_version_event("brain.Event:2", 256.5)), file_version);
  EXPECT_EQ(encode_tfrecord(encode_scalars_event({{"v/1", 1.5f}}, 1, 256.5)), v1);
  EXPECT_EQ(encode_tfrecord(encode_scalars_event({{"v/22", 16.0f}}, 2, 256.5)), v22);
}

// ---------------------------------------------------------------------------------------------
// Writing and reading back
// ---------------------------------------------------------------------------------------------

TEST_F(TensorBoardWriterTest, FileNameAndFirstRecord) {
  const double before_s = std::floor(unix_time_s());
  TensorBoardWriter writer(folder_);  // creates the folder
  const double after_s = unix_time_s();
  EXPECT_EQ(writer.path().parent_path(), folder_);
  const std::string name = writer.path().filename().string();
  std::smatch match;
  ASSERT_TRUE(std::regex_match(name, match, std::regex(R"(events\.out\.tfevents\.(\d+)\..+)")))
      << name;
  const double name_time_s = std::stod(match[1].str());
  EXPECT_GE(name_time_s, before_s);
  EXPECT_LE(name_time_s, after_s);

  // The constructor wrote (and flushed) exactly the file_version record.
  const std::string bytes = file_bytes(writer.path());
  ASSERT_EQ(bytes.size(), 12u + 24u + 4u);
  EXPECT_EQ(bytes.substr(0, 8), little_endian_bytes(24, 8));
  EXPECT_EQ(bytes.substr(8, 4),
            little_endian_bytes(mask_crc32c(bitwise_crc32c(bytes.substr(0, 8))), 4));
  const std::string data = bytes.substr(12, 24);
  EXPECT_EQ(data[0], 0x09);  // wall_time, fixed64
  std::uint64_t wall_time_bits = 0;
  for (int k = 0; k < 8; ++k) wall_time_bits |= std::uint64_t(std::uint8_t(data[1 + k])) << (8 * k);
  const double wall_time_s = std::bit_cast<double>(wall_time_bits);
  EXPECT_GE(wall_time_s, before_s);
  EXPECT_LE(wall_time_s, after_s);
  EXPECT_EQ(data.substr(9), bytes_of({0x1A, 13}) + "brain.Event:2");
  EXPECT_EQ(bytes.substr(36), little_endian_bytes(mask_crc32c(bitwise_crc32c(data)), 4));
  EXPECT_TRUE(read_tensorboard_scalars(writer.path()).empty());  // no scalars yet
}

TEST_F(TensorBoardWriterTest, ScalarsReadBackWithTagsStepsAndValues) {
  std::filesystem::path path;
  {
    TensorBoardWriter writer(folder_);
    path = writer.path();
    writer.add_scalar("train/success_rate", 0.25f, 0, 1000.5);
    writer.add_scalars({{"loss/actor", -1.75f}, {"loss/critic", 0.0f}, {"rnd", 3.0e-7f}}, 1,
                       1001.25);
    writer.add_scalar("big_step", 1.0e30f, std::int64_t(1) << 40, 1002.0);
    writer.add_scalar("negative_step", -2.0f, -5, 1003.0);
    writer.add_scalar("not_a_number", std::nanf(""), 6, 1004.0);
    writer.flush();
    EXPECT_EQ(read_tensorboard_scalars(path).size(), 7u);  // visible after flush()
    writer.add_scalar("after_flush", 9.0f, 7, 1005.0);
  }  // the destructor flushes the last one
  const auto scalars = read_tensorboard_scalars(path);
  ASSERT_EQ(scalars.size(), 8u);
  const std::vector<std::string> tags = {
      "train/success_rate", "loss/actor",    "loss/critic",  "rnd",
      "big_step",           "negative_step", "not_a_number", "after_flush"};
  const std::vector<std::int64_t> steps = {0, 1, 1, 1, std::int64_t(1) << 40, -5, 6, 7};
  const std::vector<float> values = {0.25f, -1.75f, 0.0f, 3.0e-7f, 1.0e30f, -2.0f, 0.0f, 9.0f};
  const std::vector<double> wall_times = {1000.5, 1001.25, 1001.25, 1001.25,
                                          1002.0, 1003.0,  1004.0,  1005.0};
  for (std::size_t k = 0; k < scalars.size(); ++k) {
    EXPECT_EQ(scalars[k].tag, tags[k]);
    EXPECT_EQ(scalars[k].step, steps[k]) << tags[k];
    EXPECT_EQ(scalars[k].wall_time_s, wall_times[k]) << tags[k];
    if (tags[k] == "not_a_number") {
      EXPECT_TRUE(std::isnan(scalars[k].value));
    } else {
      EXPECT_EQ(scalars[k].value, values[k]) << tags[k];
    }
  }
}

TEST_F(TensorBoardWriterTest, ResumeStartsANewFileAndTheFolderReadsBoth) {
  const std::filesystem::path first = write_three_steps();
  std::filesystem::path second;
  {
    TensorBoardWriter writer(folder_);  // the resumed run (often within the same second)
    second = writer.path();
    writer.add_scalar("train/loss", 7.0f, 2, 2000.0);
  }
  EXPECT_NE(first, second);
  EXPECT_LT(first, second);                               // name order is creation order
  EXPECT_EQ(read_tensorboard_scalars(first).size(), 3u);  // the old file is left as it was
  const auto scalars = read_tensorboard_scalars(folder_);
  ASSERT_EQ(scalars.size(), 4u);
  EXPECT_EQ(scalars[2].step, 2);
  EXPECT_EQ(scalars[2].value, 1.0f);
  EXPECT_EQ(scalars[3].step, 2);
  EXPECT_EQ(scalars[3].value, 7.0f);
}

// ---------------------------------------------------------------------------------------------
// Corruption
// ---------------------------------------------------------------------------------------------

TEST_F(TensorBoardWriterTest, CorruptDataIsDetected) {
  const std::filesystem::path path = write_three_steps();
  std::string bytes = file_bytes(path);
  const std::size_t second_record = 40;   // after the 40-byte file_version record
  bytes[second_record + 12 + 3] ^= 0x01;  // one bit of the second record's data
  write_bytes(path, bytes);
  EXPECT_EQ(runtime_error_of([&] { read_tensorboard_scalars(path); }),
            path.string() + ": record 1 at byte 40: data CRC mismatch");
}

TEST_F(TensorBoardWriterTest, CorruptLengthIsDetected) {
  const std::filesystem::path path = write_three_steps();
  std::string bytes = file_bytes(path);
  bytes[40] ^= 0x10;  // the second record's length
  write_bytes(path, bytes);
  EXPECT_EQ(runtime_error_of([&] { read_tensorboard_scalars(path); }),
            path.string() + ": record 1 at byte 40: length CRC mismatch");
  bytes = file_bytes(path);
  bytes[40] ^= 0x10;
  bytes[bytes.size() - 1] ^= 0x80;  // the last record's data CRC
  write_bytes(path, bytes);
  EXPECT_NE(runtime_error_of([&] { read_tensorboard_scalars(path); }).find("data CRC mismatch"),
            std::string::npos);
}

TEST_F(TensorBoardWriterTest, MalformedEventWithGoodCrcsIsDetected) {
  std::filesystem::create_directories(folder_);
  const std::filesystem::path path = folder_ / "events.out.tfevents.0.test";
  write_bytes(path, encode_tfrecord(encode_file_version_event("brain.Event:2", 1.0)) +
                        encode_tfrecord(bytes_of({0x2A, 0x05, 0x0A})));  // summary too short
  EXPECT_EQ(
      runtime_error_of([&] { read_tensorboard_scalars(path); }),
      path.string() + ": record 1 at byte 40: malformed Event: truncated length-delimited field");
}

TEST_F(TensorBoardWriterTest, IncompleteLastRecordIsIgnored) {
  const std::filesystem::path path = write_three_steps();
  const std::string bytes = file_bytes(path);
  for (const std::size_t cut : {1, 4, 11, 20}) {  // killed while writing the last record
    write_bytes(path, bytes.substr(0, bytes.size() - cut));
    const auto scalars = read_tensorboard_scalars(path);
    ASSERT_EQ(scalars.size(), 2u) << "cut " << cut;
    EXPECT_EQ(scalars[1].step, 1);
  }
}

TEST_F(TensorBoardWriterTest, UnreadableFileIsNamed) {
  EXPECT_EQ(runtime_error_of([&] { read_tensorboard_scalars(folder_ / "none.tfevents"); }),
            (folder_ / "none.tfevents").string() + ": cannot open for reading");
}

}  // namespace
}  // namespace nsr::experiments
