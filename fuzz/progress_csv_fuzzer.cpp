// Fuzz harness of the progress.csv readers: feeds the input's first part as a run folder's
// progress.csv to ProgressLog::read (experiments/progress_log), to a resumed ProgressLog (which
// keeps the rows before its checkpoint's cycle and rewrites the file), and, with the second
// part (or a valid one) as the folder's config.yaml, to read_run_results (experiments/
// run_results, what `nsr plot` reads). Each row ProgressLog::read accepts must format (as
// append writes it) into a line that reads back as the same row.
//
// Input: PROGRESS_CSV [kPartSeparator CONFIG_YAML]; the resumed log keeps the rows with cycle
// < 1 + (input size mod 5).

#include <cmath>
#include <cstdint>
#include <stdexcept>
#include <string>
#include <vector>

#include "experiments/progress_log.h"
#include "experiments/run_results.h"
#include "fuzz/fuzz_support.h"
#include "rl/trainer.h"

namespace {

// Between the parts of an input.
constexpr std::string_view kPartSeparator = "\n#@@ config.yaml @@\n";

// A run folder's config.yaml that read_run_results accepts.
constexpr std::string_view kValidConfig = "name: fuzz\nmethod: nsr\ntask: FetchPush\nseed: 3\n";

// Whether two numbers are the same, NaN equal to NaN.
bool same_number(double a, double b) { return a == b || (std::isnan(a) && std::isnan(b)); }

// Whether two rows are the same field for field (the times rounded as append writes them: the
// caller compares a row read back with the row formatted from it, so both are rounded).
bool same_row(const nsr::experiments::ProgressRow& a, const nsr::experiments::ProgressRow& b) {
  if (a.success_rate.has_value() != b.success_rate.has_value()) return false;
  if (a.success_rate && !same_number(*a.success_rate, *b.success_rate)) return false;
  return a.epoch == b.epoch && a.cycle == b.cycle && a.env_steps == b.env_steps &&
         a.episodes == b.episodes && a.updates == b.updates &&
         same_number(a.actor_loss, b.actor_loss) && same_number(a.critic_loss, b.critic_loss) &&
         same_number(a.rnd_loss, b.rnd_loss) && same_number(a.weight_mean, b.weight_mean) &&
         same_number(a.weight_max, b.weight_max) && same_number(a.time_total_s, b.time_total_s) &&
         same_number(a.time_env_s, b.time_env_s) && same_number(a.time_update_s, b.time_update_s);
}

// The rows of `text` as ProgressLog::read reads them from a file.
std::vector<nsr::experiments::ProgressRow> read_rows(const std::filesystem::path& path,
                                                     std::string_view text) {
  nsr::fuzz::write_file(path, text);
  return nsr::experiments::ProgressLog::read(path);
}

}  // namespace

// ---------------------------------------------------------------------------------------------
// The harness
// ---------------------------------------------------------------------------------------------

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::vector<std::string_view> parts =
      nsr::fuzz::split_input(nsr::fuzz::as_text(data, size), kPartSeparator, 2);
  const std::filesystem::path folder = nsr::fuzz::scratch_folder() / "runs" / "seed3";
  const std::filesystem::path progress = folder / "progress.csv";

  // The reader of the log, and formatting what it read.
  try {
    const std::vector<nsr::experiments::ProgressRow> rows = read_rows(progress, parts[0]);
    std::string formatted = nsr::experiments::ProgressLog::header() + "\n";
    for (const nsr::experiments::ProgressRow& row : rows)
      formatted += nsr::experiments::ProgressLog::format_row(row) + "\n";
    const std::vector<nsr::experiments::ProgressRow> again =
        read_rows(folder / "formatted.csv", formatted);
    if (again.size() != rows.size()) nsr::fuzz::finding("formatted rows read back differently");
    // The formatted rows are rounded as append rounds; formatted once more they must be stable.
    std::string twice = nsr::experiments::ProgressLog::header() + "\n";
    for (const nsr::experiments::ProgressRow& row : again)
      twice += nsr::experiments::ProgressLog::format_row(row) + "\n";
    if (twice != formatted) {
      const std::vector<nsr::experiments::ProgressRow> third =
          read_rows(folder / "twice.csv", twice);
      for (std::size_t i = 0; i < again.size(); ++i)
        if (!same_row(again[i], third[i]))
          nsr::fuzz::finding("a formatted row does not read back as the same row");
    }
  } catch (const std::runtime_error& error) {
    nsr::fuzz::expect_one_line_error(error);
  }

  // A resumed log: keeps the rows before its checkpoint and rewrites the file.
  try {
    nsr::fuzz::write_file(progress, parts[0]);
    nsr::experiments::ProgressLog resumed(progress, std::int64_t(1 + size % 5));
  } catch (const std::runtime_error& error) {
    nsr::fuzz::expect_one_line_error(error);
  }

  // The plots' reader, with the folder's config.yaml.
  try {
    nsr::fuzz::write_file(progress, parts[0]);
    nsr::fuzz::write_file(folder / "config.yaml", parts.size() > 1 ? parts[1] : kValidConfig);
    (void)nsr::experiments::read_run_results(folder);
  } catch (const std::runtime_error& error) {
    nsr::fuzz::expect_one_line_error(error);
  }
  return 0;
}

// ---------------------------------------------------------------------------------------------
// Seeds: progress.csv files that ProgressLog writes
// ---------------------------------------------------------------------------------------------

std::vector<nsr::fuzz::GeneratedSeed> nsr::fuzz::generated_seeds() {
  const std::filesystem::path path = scratch_folder() / "seed" / "progress.csv";
  std::filesystem::create_directories(path.parent_path());
  std::string written;
  {
    nsr::experiments::ProgressLog log(path, 0);
    for (int cycle = 0; cycle < 4; ++cycle) {
      nsr::rl::CycleReport report;
      report.epoch = cycle / 2;
      report.env_steps = 100 * (cycle + 1);
      report.episodes = 2 * (cycle + 1);
      report.updates = 40 * (cycle + 1);
      report.cycle = cycle % 2;
      report.evaluated = cycle % 2 == 1;
      if (report.evaluated) report.success_rate = 0.25 * cycle;
      report.actor_loss = -0.5 / (cycle + 1);
      report.critic_loss = cycle == 3 ? std::nan("") : 0.01 * cycle;
      report.rnd_loss = 1e-7;
      report.weight_mean = 1.5;
      report.weight_max = 3.0;
      report.time_total_s = 12.345 * (cycle + 1);
      report.time_env_s = 4.5;
      report.time_update_s = 7.25;
      log.append(report, cycle);
    }
  }
  written = read_file(path);
  std::vector<GeneratedSeed> seeds;
  seeds.push_back({"progress", written});
  seeds.push_back({"progress_with_config",
                   written + std::string(kPartSeparator) +
                       "name: fig3_push_nsr\nmethod: nsr\nlabel: \"NSR\"\ntask: FetchPush\n"});
  // A killed writer's file: a partial last line, and "\r\n" line ends.
  seeds.push_back({"partial_last_line", written + "4,4,500,10"});
  std::string crlf;
  for (const char c : written) crlf += c == '\n' ? std::string("\r\n") : std::string(1, c);
  seeds.push_back({"crlf", crlf});
  return seeds;
}
