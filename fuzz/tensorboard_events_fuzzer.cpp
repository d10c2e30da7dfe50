// Fuzz harness of the TensorBoard event reader (experiments/tensorboard_writer,
// read_tensorboard_scalars: what the tests and plots read back). The first input byte picks how
// the rest becomes the event file of a run's tensorboard/ folder:
//   even: the rest is the whole file (TFRecord framing and CRCs included);
//   odd:  the rest is cut at kRecordSeparator into Event messages, each framed as a TFRecord
//         with the right CRCs, so that the Event decoder itself is fuzzed.
// Every scalar read must encode (encode_scalars_event) into an event that reads back as the
// same scalar, bit for bit.

#include <bit>
#include <cstdint>
#include <cstring>
#include <stdexcept>
#include <string>
#include <vector>

#include "experiments/tensorboard_writer.h"
#include "fuzz/fuzz_support.h"

namespace {

// Between the Event messages of an odd input.
constexpr std::string_view kRecordSeparator = "#@@event@@#";

// Whether two scalars are the same, bit for bit.
bool same_scalar(const nsr::experiments::TensorBoardScalar& a,
                 const nsr::experiments::TensorBoardScalar& b) {
  return a.tag == b.tag && a.step == b.step &&
         std::bit_cast<std::uint32_t>(a.value) == std::bit_cast<std::uint32_t>(b.value) &&
         std::bit_cast<std::uint64_t>(a.wall_time_s) == std::bit_cast<std::uint64_t>(b.wall_time_s);
}

}  // namespace

// ---------------------------------------------------------------------------------------------
// The harness
// ---------------------------------------------------------------------------------------------

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size == 0) return 0;
  const std::string_view rest = nsr::fuzz::as_text(data + 1, size - 1);
  std::string file;
  if (data[0] & 1) {
    for (const std::string_view event : nsr::fuzz::split_input(rest, kRecordSeparator, size))
      file += nsr::experiments::encode_tfrecord(event);
  } else {
    file = rest;
  }
  const std::filesystem::path folder = nsr::fuzz::scratch_folder() / "tensorboard";
  nsr::fuzz::write_file(folder / "events.out.tfevents.1766000000.fuzz", file);

  std::vector<nsr::experiments::TensorBoardScalar> scalars;
  try {
    scalars = nsr::experiments::read_tensorboard_scalars(folder);
  } catch (const std::runtime_error& error) {
    nsr::fuzz::expect_one_line_error(error);
    return 0;
  }
  // Each scalar, written again, reads back the same.
  std::string written;
  for (const nsr::experiments::TensorBoardScalar& scalar : scalars)
    written += nsr::experiments::encode_tfrecord(nsr::experiments::encode_scalars_event(
        {{scalar.tag, scalar.value}}, scalar.step, scalar.wall_time_s));
  const std::filesystem::path again = nsr::fuzz::scratch_folder() / "written.tfevents";
  nsr::fuzz::write_file(again, written);
  std::vector<nsr::experiments::TensorBoardScalar> read_again;
  try {
    read_again = nsr::experiments::read_tensorboard_scalars(again);
  } catch (const std::runtime_error& error) {
    nsr::fuzz::finding(std::string("written scalars do not read back: ") + error.what());
  }
  if (read_again.size() != scalars.size()) nsr::fuzz::finding("written scalars read back fewer");
  for (std::size_t i = 0; i < scalars.size(); ++i)
    if (!same_scalar(scalars[i], read_again[i]))
      nsr::fuzz::finding("a written scalar reads back differently: " + scalars[i].tag);
  return 0;
}

// ---------------------------------------------------------------------------------------------
// Seeds: event files that TensorBoardWriter writes, whole and as Event messages
// ---------------------------------------------------------------------------------------------

std::vector<nsr::fuzz::GeneratedSeed> nsr::fuzz::generated_seeds() {
  const std::filesystem::path folder = scratch_folder() / "seed_events";
  std::filesystem::path path;
  {
    nsr::experiments::TensorBoardWriter writer(folder);
    writer.add_scalar("train/success_rate", 0.25f, 1, 1766000000.5);
    writer.add_scalars(
        {{"train/actor_loss", -0.5f}, {"train/critic_loss", 0.0f}, {"train/rnd_loss", 1e-7f}}, 2,
        1766000001.25);
    writer.add_scalar("test/success_rate", -0.0f, -3, 0.0);
    writer.flush();
    path = writer.path();
  }
  std::vector<GeneratedSeed> seeds;
  const std::string file = read_file(path);
  seeds.push_back({"event_file", with_first_byte('\0', file)});
  seeds.push_back({"killed_writer", with_first_byte('\0', file.substr(0, file.size() - 7))});
  const std::vector<std::string> events = {
      nsr::experiments::encode_file_version_event("brain.Event:2", 1766000000.0),
      nsr::experiments::encode_scalars_event({{"train/success_rate", 0.5f}}, 7, 1766000002.0),
      nsr::experiments::encode_scalars_event({{"a", 1.0f}, {"b", -2.0f}}, 1 << 20, 3.5)};
  seeds.push_back({"events", with_first_byte('\1', join_parts(events, kRecordSeparator))});
  return seeds;
}
