// Replays inputs through one fuzz harness of fuzz/ in the normal build, without libFuzzer: the
// harness's own seeds (nsr::fuzz::generated_seeds) and every file below the folders (or the
// files) named on the command line, each once through LLVMFuzzerTestOneInput. A crash, a
// sanitizer report or a broken invariant aborts (the test fails); a folder that does not exist
// holds no inputs (a harness without regressions).
//
// Usage: <topic>_fuzz_replay [FOLDER_OR_FILE...]

#include <algorithm>
#include <cstdint>
#include <filesystem>
#include <iostream>
#include <string>
#include <system_error>
#include <vector>

#include "fuzz/fuzz_support.h"

namespace {

// Runs one input through the harness.
void replay(const std::string& bytes) {
  LLVMFuzzerTestOneInput(reinterpret_cast<const std::uint8_t*>(bytes.data()), bytes.size());
}

// The regular files at or below `path`, sorted (none when it does not exist).
std::vector<std::filesystem::path> input_files(const std::filesystem::path& path) {
  std::vector<std::filesystem::path> files;
  std::error_code error;
  if (std::filesystem::is_regular_file(path, error)) return {path};
  if (!std::filesystem::is_directory(path, error)) return {};
  for (const auto& entry : std::filesystem::recursive_directory_iterator(path, error))
    if (entry.is_regular_file()) files.push_back(entry.path());
  std::sort(files.begin(), files.end());
  return files;
}

}  // namespace

int main(int argc, char** argv) {
  LLVMFuzzerInitialize(&argc, &argv);
  const std::vector<nsr::fuzz::GeneratedSeed> seeds = nsr::fuzz::generated_seeds();
  for (const nsr::fuzz::GeneratedSeed& seed : seeds) replay(seed.bytes);
  std::size_t files = 0;
  for (int i = 1; i < argc; ++i) {
    for (const std::filesystem::path& file : input_files(argv[i])) {
      replay(nsr::fuzz::read_file(file));
      ++files;
    }
  }
  std::cout << "replayed " << seeds.size() << " seeds and " << files << " files" << std::endl;
  return 0;
}
