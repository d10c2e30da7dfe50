#pragma once
// What the fuzz harnesses of fuzz/ share: a private scratch folder for the files a harness
// writes (parsers that take a path read them there), splitting one input into several files,
// the check that an error is the project's one-line kind, and the seeds each harness makes
// from the project's own files and writers.
//
// Every harness defines LLVMFuzzerTestOneInput and nsr::fuzz::generated_seeds. Run with the
// environment variable NSR_FUZZ_WRITE_SEEDS=FOLDER, a harness writes its seeds into FOLDER and
// exits (scripts/fuzz.sh makes its corpora so); tests/fuzz/ replays them in the normal suite.

#include <cstddef>
#include <cstdint>
#include <exception>
#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

// ---------------------------------------------------------------------------------------------
// The libFuzzer entry points
// ---------------------------------------------------------------------------------------------

// Runs the parser of the harness on one input; returns 0 (libFuzzer's convention). A crash, a
// sanitizer report, an exception of an unexpected type or a broken invariant aborts.
extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size);
// Called by libFuzzer before the first input: writes the seeds and exits when
// NSR_FUZZ_WRITE_SEEDS is set (see above).
extern "C" int LLVMFuzzerInitialize(int* argc, char*** argv);

namespace nsr::fuzz {

// ---------------------------------------------------------------------------------------------
// Files
// ---------------------------------------------------------------------------------------------

// This process's scratch folder, created on first use and removed at exit: the folder that the
// environment variable NSR_FUZZ_SCRATCH names, else nsr-fuzz-<pid>/ in /dev/shm when there is
// one, else in the system's temporary folder.
const std::filesystem::path& scratch_folder();

// Writes `bytes` to `path` (replacing it, creating its folder); aborts when it cannot, as the
// harness itself is then broken.
void write_file(const std::filesystem::path& path, std::string_view bytes);

// The whole file at `path`; aborts when it cannot be read.
std::string read_file(const std::filesystem::path& path);

// The project's file at `relative_path` (below the source folder, e.g. "robots/fetch.urdf").
std::string project_file(const std::string& relative_path);

// ---------------------------------------------------------------------------------------------
// Inputs
// ---------------------------------------------------------------------------------------------

// The input as text.
inline std::string_view as_text(const std::uint8_t* data, std::size_t size) {
  return {reinterpret_cast<const char*>(data), size};
}

// `input` cut at each `separator`, into at most `max_parts` parts (the last part keeps any
// further separators).
std::vector<std::string_view> split_input(std::string_view input, std::string_view separator,
                                          std::size_t max_parts);

// `byte` followed by `rest`: an input whose first byte picks a harness's mode (built by appending:
// GCC 12 warns falsely about std::string(1, c) + text).
std::string with_first_byte(char byte, std::string_view rest);

// `parts` joined with `separator` (for writing seeds that split_input cuts again).
std::string join_parts(const std::vector<std::string>& parts, std::string_view separator);

// ---------------------------------------------------------------------------------------------
// Findings
// ---------------------------------------------------------------------------------------------

// Reports a broken invariant of a parser (what, and the harness) on stderr and aborts, so that
// libFuzzer records the input as a crash.
[[noreturn]] void finding(const std::string& what);

// Checks that an error the parser throws by design is the project's kind: a non-empty message
// of one line. Otherwise a finding.
void expect_one_line_error(const std::exception& error);

// ---------------------------------------------------------------------------------------------
// Seeds
// ---------------------------------------------------------------------------------------------

// A seed input: a file name for the corpus and its bytes.
struct GeneratedSeed {
  std::string name;   // file name in the corpus folder (no folders)
  std::string bytes;  // the input
};

// The seeds of this harness, made from the project's own files (configs, action files, URDFs)
// and writers (checkpoints, progress.csv, event files); defined by each harness.
std::vector<GeneratedSeed> generated_seeds();

}  // namespace nsr::fuzz
