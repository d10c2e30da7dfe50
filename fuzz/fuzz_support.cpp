// What the fuzz harnesses share (see fuzz_support.h).

#include "fuzz/fuzz_support.h"

#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <iostream>
#include <sstream>
#include <system_error>

#ifndef NSR_SOURCE_DIR
#error "NSR_SOURCE_DIR (the project's source folder) must be defined"
#endif

namespace nsr::fuzz {
namespace {

// Removes the scratch folder at exit.
void remove_scratch_folder() {
  std::error_code error;
  std::filesystem::remove_all(scratch_folder(), error);
}

}  // namespace

// ---------------------------------------------------------------------------------------------
// Files
// ---------------------------------------------------------------------------------------------

const std::filesystem::path& scratch_folder() {
  static const std::filesystem::path folder = [] {
    std::error_code error;
    if (const char* chosen = std::getenv("NSR_FUZZ_SCRATCH"); chosen && *chosen) {
      std::filesystem::create_directories(chosen, error);
      if (error) finding(std::string("cannot create the scratch folder ") + chosen);
      return std::filesystem::path(chosen);
    }
    std::filesystem::path parent = "/dev/shm";
    if (!std::filesystem::is_directory(parent, error) || ::access(parent.c_str(), W_OK) != 0)
      parent = std::filesystem::temp_directory_path();
    const std::filesystem::path made = parent / ("nsr-fuzz-" + std::to_string(::getpid()));
    std::filesystem::remove_all(made, error);
    std::filesystem::create_directories(made, error);
    if (error) finding("cannot create the scratch folder " + made.string());
    return made;
  }();
  static const bool removed_at_exit = [] { return std::atexit(remove_scratch_folder) == 0; }();
  (void)removed_at_exit;
  return folder;
}

void write_file(const std::filesystem::path& path, std::string_view bytes) {
  std::error_code error;
  std::filesystem::create_directories(path.parent_path(), error);
  std::FILE* file = std::fopen(path.c_str(), "wb");
  if (!file) finding("cannot create " + path.string());
  const bool written = std::fwrite(bytes.data(), 1, bytes.size(), file) == bytes.size();
  if (std::fclose(file) != 0 || !written) finding("cannot write " + path.string());
}

std::string read_file(const std::filesystem::path& path) {
  std::ifstream file(path, std::ios::binary);
  if (!file) finding("cannot open " + path.string());
  std::ostringstream text;
  text << file.rdbuf();
  return text.str();
}

std::string project_file(const std::string& relative_path) {
  return read_file(std::filesystem::path(NSR_SOURCE_DIR) / relative_path);
}

// ---------------------------------------------------------------------------------------------
// Inputs
// ---------------------------------------------------------------------------------------------

std::vector<std::string_view> split_input(std::string_view input, std::string_view separator,
                                          std::size_t max_parts) {
  std::vector<std::string_view> parts;
  while (parts.size() + 1 < max_parts) {
    const std::size_t at = input.find(separator);
    if (at == std::string_view::npos) break;
    parts.push_back(input.substr(0, at));
    input.remove_prefix(at + separator.size());
  }
  parts.push_back(input);
  return parts;
}

std::string with_first_byte(char byte, std::string_view rest) {
  std::string input(1, byte);
  input.append(rest);
  return input;
}

std::string join_parts(const std::vector<std::string>& parts, std::string_view separator) {
  std::string joined;
  for (std::size_t i = 0; i < parts.size(); ++i) {
    if (i > 0) joined.append(separator);
    joined += parts[i];
  }
  return joined;
}

// ---------------------------------------------------------------------------------------------
// Findings
// ---------------------------------------------------------------------------------------------

void finding(const std::string& what) {
  std::cerr << "nsr fuzz finding: " << what << std::endl;
  std::abort();
}

void expect_one_line_error(const std::exception& error) {
  const std::string_view message = error.what();
  if (message.empty()) finding("an error without a message");
  if (message.find_first_of("\n\r") != std::string_view::npos)
    finding("an error of more than one line: " + std::string(message));
}

}  // namespace nsr::fuzz

// ---------------------------------------------------------------------------------------------
// Writing the seeds
// ---------------------------------------------------------------------------------------------

extern "C" int LLVMFuzzerInitialize(int* /*argc*/, char*** /*argv*/) {
  const char* folder = std::getenv("NSR_FUZZ_WRITE_SEEDS");
  if (!folder || !*folder) return 0;
  const std::vector<nsr::fuzz::GeneratedSeed> seeds = nsr::fuzz::generated_seeds();
  for (const nsr::fuzz::GeneratedSeed& seed : seeds)
    nsr::fuzz::write_file(std::filesystem::path(folder) / seed.name, seed.bytes);
  std::cout << "wrote " << seeds.size() << " seeds to " << folder << std::endl;
  std::exit(0);
}
