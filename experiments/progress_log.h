#pragma once
// The run folder's progress.csv: one row per training cycle, for plots and for watching a run.
//
// Columns, in this order (the header line is exactly these names, comma-separated):
//   epoch          the cycle's epoch, from 0 (rl::CycleReport::epoch)
//   cycle          the GLOBAL cycle index of the run, from 0: epoch * cycles_per_epoch + the
//                  cycle within its epoch (after Trainer::run_cycle that is cycles_done() - 1);
//                  it counts across epochs and is never reset, so it is unique per row
//   env_steps      training env steps so far (all processes), exact integer
//   episodes       training episodes so far, exact integer
//   updates        minibatch updates so far, exact integer
//   success_rate   the evaluation after this cycle (%.6g); EMPTY when the cycle had none
//   actor_loss, critic_loss, rnd_loss, weight_mean, weight_max   %.6g ("nan"/"inf" as such)
//   time_total_s, time_env_s, time_update_s                      seconds, %.3f
// Numbers are written locale-independently ('.' decimal point).
//
// Crash safety and resume: every append writes one whole line with one write(2) and fsyncs
// the file, so a killed run leaves complete lines (at worst a partial last line, without its
// newline, which readers ignore) and every row append() returned from is on disk, also after a
// power loss, before the checkpoint of any later cycle. (Appending, not rewriting the whole file
// per row through io::AtomicFileWriter, which would cost O(rows) a row.) An append that fails (a
// full disk, a file-size limit) cuts the file back to its length before the append, so it never
// leaves a partial row behind. A resumed run opens the log with the number of cycles its
// checkpoint holds, n: the header and exactly the rows with cycle < n are kept (later rows were
// written after that checkpoint and will be written again), a partial last line is dropped, and
// the file is rewritten through io::AtomicFileWriter (temporary file, fsync, rename, fsync of the
// folder) before appending continues; a new run's header is written the same way.

#include <cstdint>
#include <filesystem>
#include <fstream>
#include <optional>
#include <string>
#include <vector>

#include "rl/trainer.h"

namespace nsr::experiments {

// ---------------------------------------------------------------------------------------------
// One row of progress.csv
// ---------------------------------------------------------------------------------------------

// A parsed row (see the column list above).
struct ProgressRow {
  std::int64_t epoch = 0;      // from 0
  std::int64_t cycle = 0;      // global cycle index, from 0
  std::int64_t env_steps = 0;  // totals of the run so far
  std::int64_t episodes = 0;
  std::int64_t updates = 0;
  std::optional<double> success_rate;  // empty: no evaluation after this cycle
  double actor_loss = 0.0;             // means over the cycle's updates
  double critic_loss = 0.0;
  double rnd_loss = 0.0;
  double weight_mean = 0.0;
  double weight_max = 0.0;
  double time_total_s = 0.0;  // wall times of the run so far
  double time_env_s = 0.0;
  double time_update_s = 0.0;
};

// ---------------------------------------------------------------------------------------------
// The log
// ---------------------------------------------------------------------------------------------

// progress.csv, open for appending.
class ProgressLog {
 public:
  // The column names, in file order.
  static const std::vector<std::string>& columns();
  // The header line (columns joined by ',', no newline).
  static const std::string& header();

  // Opens `path`. resume_after_cycles = 0 (a new run): writes a fresh file holding only the
  // header (an existing file is replaced). resume_after_cycles = n > 0: keeps the header and
  // the rows with cycle < n, drops later rows and a partial last line, rewriting the file
  // atomically; a missing or empty file is started afresh. Throws std::runtime_error (one line
  // naming the file) when the file cannot be read or written, its header differs from
  // header(), or a kept row is malformed; std::invalid_argument when n < 0.
  ProgressLog(const std::filesystem::path& path, std::int64_t resume_after_cycles);
  // Closes the file.
  ~ProgressLog();
  ProgressLog(const ProgressLog&) = delete;
  ProgressLog& operator=(const ProgressLog&) = delete;

  // Writes one row for `report`, with `global_cycle` as the cycle column (see above), straight
  // to the file, and fsyncs it. Throws std::invalid_argument when global_cycle is negative or
  // not greater than the last row's, std::runtime_error "FILE: cannot append a row: <strerror>"
  // ("FILE: cannot sync a row to disk: ...") when writing (syncing) fails (the file is then cut
  // back to what it was before).
  void append(const rl::CycleReport& report, std::int64_t global_cycle);

  // The file.
  const std::filesystem::path& path() const { return path_; }
  // Rows in the file (kept on resume plus appended).
  std::int64_t rows() const { return rows_; }
  // The success rate of the last row that has one (kept on resume or appended); none before
  // the first evaluation. A resumed run reports its last evaluation with it.
  const std::optional<double>& last_success_rate() const { return last_success_rate_; }

  // Parses a progress.csv. The header must equal header(); a partial last line (no trailing
  // newline, as a killed writer leaves) is ignored; "\r\n" line ends are accepted. Throws
  // std::runtime_error "FILE:LINE: what is wrong" (or "FILE: ..." for an unreadable file).
  static std::vector<ProgressRow> read(const std::filesystem::path& path);

  // The CSV line of one row (no newline), as append writes it.
  static std::string format_row(const ProgressRow& row);
  // The row that append writes for `report` at `global_cycle`.
  static ProgressRow row_of(const rl::CycleReport& report, std::int64_t global_cycle);

 private:
  std::filesystem::path path_;               // progress.csv
  int descriptor_ = -1;                      // open for appending (O_APPEND)
  std::int64_t size_ = 0;                    // bytes in the file
  std::int64_t rows_ = 0;                    // rows in the file
  std::int64_t last_cycle_ = -1;             // cycle of the last row (-1: none)
  std::optional<double> last_success_rate_;  // of the last row with an evaluation
};

}  // namespace nsr::experiments
