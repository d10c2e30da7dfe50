// The run folder's progress.csv (see progress_log.h).

#include "experiments/progress_log.h"

#include <fcntl.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <charconv>
#include <cstring>
#include <fstream>
#include <iterator>
#include <stdexcept>
#include <string_view>
#include <system_error>

#include "io/atomic_file_writer.h"
#include "sim/printable_text.h"

namespace nsr::experiments {
namespace {

constexpr std::size_t kColumnCount = 14;  // of progress.csv

// ---------------------------------------------------------------------------------------------
// Files
// ---------------------------------------------------------------------------------------------

// The whole content of `path`; throws std::runtime_error naming it when it cannot be read.
std::string read_whole_file(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::runtime_error(path.string() + ": cannot open for reading");
  std::string content((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  if (in.bad()) throw std::runtime_error(path.string() + ": read failed");
  return content;
}

// ---------------------------------------------------------------------------------------------
// Lines and fields
// ---------------------------------------------------------------------------------------------

// A complete line of the file (its '\n' and a '\r' before it removed), with its 1-based number.
struct Line {
  std::string_view text;
  int number = 0;
};

// The complete lines of `content`: a last line without '\n' (partial) is left out.
std::vector<Line> complete_lines(std::string_view content) {
  std::vector<Line> lines;
  std::size_t begin = 0;
  int number = 1;
  while (true) {
    const std::size_t end = content.find('\n', begin);
    if (end == std::string_view::npos) break;
    std::string_view text = content.substr(begin, end - begin);
    if (!text.empty() && text.back() == '\r') text.remove_suffix(1);
    lines.push_back({text, number});
    begin = end + 1;
    ++number;
  }
  return lines;
}

// The comma-separated fields of `line`.
std::vector<std::string_view> split_fields(std::string_view line) {
  std::vector<std::string_view> fields;
  std::size_t begin = 0;
  while (true) {
    const std::size_t end = line.find(',', begin);
    fields.push_back(line.substr(begin, end == std::string_view::npos ? end : end - begin));
    if (end == std::string_view::npos) return fields;
    begin = end + 1;
  }
}

// Parses rows of one file, naming it and the line in errors.
class RowParser {
 public:
  explicit RowParser(const std::filesystem::path& path) : path_(path.string()) {}

  // Throws unless `line` is the header (line 1).
  void check_header(const Line& line) const {
    if (line.text != ProgressLog::header()) {
      throw std::runtime_error(location(line) + "not a progress.csv header: '" +
                               sim::printable_text(line.text) + "' (expected '" +
                               ProgressLog::header() + "')");
    }
  }

  // The row on `line`; throws std::runtime_error "FILE:LINE: ..." when malformed.
  ProgressRow parse(const Line& line) const {
    const std::vector<std::string_view> fields = split_fields(line.text);
    if (fields.size() != kColumnCount) {
      throw std::runtime_error(location(line) + "expected " + std::to_string(kColumnCount) +
                               " fields, got " + std::to_string(fields.size()));
    }
    std::size_t next = 0;
    // The next field as an integer / a number; `column` indexes ProgressLog::columns().
    auto integer = [&](std::int64_t& value) {
      const std::size_t column = next++;
      const std::string_view field = fields[column];
      const auto [end, ec] = std::from_chars(field.data(), field.data() + field.size(), value);
      if (field.empty() || ec != std::errc() || end != field.data() + field.size()) {
        throw bad_field(line, column, "an integer");
      }
    };
    auto number = [&](double& value) {
      const std::size_t column = next++;
      const std::string_view field = fields[column];
      const auto [end, ec] = std::from_chars(field.data(), field.data() + field.size(), value);
      if (field.empty() || ec != std::errc() || end != field.data() + field.size()) {
        throw bad_field(line, column, "a number");
      }
    };
    ProgressRow row;
    integer(row.epoch);
    integer(row.cycle);
    integer(row.env_steps);
    integer(row.episodes);
    integer(row.updates);
    if (fields[next].empty()) {
      ++next;  // no evaluation after this cycle
    } else {
      double success_rate = 0.0;
      number(success_rate);
      row.success_rate = success_rate;
    }
    number(row.actor_loss);
    number(row.critic_loss);
    number(row.rnd_loss);
    number(row.weight_mean);
    number(row.weight_max);
    number(row.time_total_s);
    number(row.time_env_s);
    number(row.time_update_s);
    return row;
  }

 private:
  // "FILE:LINE: ".
  std::string location(const Line& line) const {
    return path_ + ":" + std::to_string(line.number) + ": ";
  }
  // The error for field `column` of `line`, which is not `expected`.
  std::runtime_error bad_field(const Line& line, std::size_t column,
                               const std::string& expected) const {
    return std::runtime_error(location(line) + "column '" + ProgressLog::columns()[column] +
                              "': '" + sim::printable_text(split_fields(line.text)[column]) +
                              "' is not " + expected);
  }

  std::string path_;  // for messages
};

// ---------------------------------------------------------------------------------------------
// Number formatting (locale-independent)
// ---------------------------------------------------------------------------------------------

// `value` as %.6g.
void append_general(std::string& out, double value) {
  char buffer[64];
  const auto result =
      std::to_chars(buffer, buffer + sizeof buffer, value, std::chars_format::general, 6);
  out.append(buffer, result.ptr);
}

// `value` as %.3f ("nan"/"inf" as such).
void append_fixed3(std::string& out, double value) {
  char buffer[512];  // room for the largest double in fixed notation
  const auto result =
      std::to_chars(buffer, buffer + sizeof buffer, value, std::chars_format::fixed, 3);
  out.append(buffer, result.ptr);
}

}  // namespace

// ---------------------------------------------------------------------------------------------
// ProgressLog
// ---------------------------------------------------------------------------------------------

const std::vector<std::string>& ProgressLog::columns() {
  static const std::vector<std::string> names = {
      "epoch",        "cycle",        "env_steps",   "episodes",     "updates",
      "success_rate", "actor_loss",   "critic_loss", "rnd_loss",     "weight_mean",
      "weight_max",   "time_total_s", "time_env_s",  "time_update_s"};
  return names;
}

const std::string& ProgressLog::header() {
  static const std::string line = [] {
    std::string joined;
    for (const std::string& name : columns()) {
      if (!joined.empty()) joined += ',';
      joined += name;
    }
    return joined;
  }();
  return line;
}

ProgressLog::ProgressLog(const std::filesystem::path& path, std::int64_t resume_after_cycles)
    : path_(path) {
  if (resume_after_cycles < 0) {
    throw std::invalid_argument(path.string() + ": cannot resume after " +
                                std::to_string(resume_after_cycles) + " cycles");
  }
  std::string content = header() + "\n";
  std::error_code ec;
  if (resume_after_cycles > 0 && std::filesystem::exists(path, ec)) {
    const std::string old_content = read_whole_file(path);
    const std::vector<Line> lines = complete_lines(old_content);
    const RowParser parser(path);
    if (lines.empty()) {
      // Nothing complete: a run killed while writing its header, or an empty file.
      if (header().compare(0, old_content.size(), old_content) != 0) {
        parser.check_header({old_content, 1});  // throws: not a progress.csv
      }
    } else {
      parser.check_header(lines.front());
      for (std::size_t k = 1; k < lines.size(); ++k) {
        if (lines[k].text.empty()) continue;
        const ProgressRow row = parser.parse(lines[k]);
        if (row.cycle >= resume_after_cycles) continue;  // after the checkpoint
        content.append(lines[k].text);
        content += '\n';
        ++rows_;
        last_cycle_ = std::max(last_cycle_, row.cycle);
        if (row.success_rate) last_success_rate_ = row.success_rate;
      }
    }
  }
  io::write_file_atomically(path, content);
  descriptor_ = ::open(path.c_str(), O_WRONLY | O_APPEND | O_CLOEXEC);
  if (descriptor_ < 0)
    throw std::runtime_error(path.string() +
                             ": cannot open for appending: " + std::strerror(errno));
  size_ = std::int64_t(content.size());
}

ProgressLog::~ProgressLog() {
  if (descriptor_ >= 0) ::close(descriptor_);
}

void ProgressLog::append(const rl::CycleReport& report, std::int64_t global_cycle) {
  if (global_cycle < 0 || global_cycle <= last_cycle_) {
    throw std::invalid_argument(path_.string() + ": cycle " + std::to_string(global_cycle) +
                                " appended after cycle " + std::to_string(last_cycle_));
  }
  const std::string line = format_row(row_of(report, global_cycle)) + "\n";
  // An append, not a whole-file rewrite through io::AtomicFileWriter: rewriting the file every
  // cycle would cost O(rows) per row, O(rows^2) per run, for the same guarantee. One write(2)
  // per line (a row is far below the size the kernel writes in one piece); a short write goes
  // on with the rest. Then fsync: the row is on disk before append returns, so before any
  // checkpoint of a later cycle is (a power loss cannot leave a checkpoint whose rows are lost).
  // A failed write or fsync cuts the file back to its old length.
  std::size_t written = 0;
  const auto fail = [&](const std::string& what, int error) {
    if (::ftruncate(descriptor_, off_t(size_)) != 0) {
      // Nothing more to do: readers drop a partial last line.
    }
    throw std::runtime_error(path_.string() + ": " + what + ": " + std::strerror(error));
  };
  while (written < line.size()) {
    const ssize_t result = ::write(descriptor_, line.data() + written, line.size() - written);
    if (result < 0 && errno == EINTR) continue;
    if (result <= 0) fail("cannot append a row", result < 0 ? errno : ENOSPC);
    written += std::size_t(result);
  }
  if (::fsync(descriptor_) != 0) fail("cannot sync a row to disk", errno);
  size_ += std::int64_t(line.size());
  ++rows_;
  last_cycle_ = global_cycle;
  if (report.evaluated) last_success_rate_ = report.success_rate;
}

ProgressRow ProgressLog::row_of(const rl::CycleReport& report, std::int64_t global_cycle) {
  ProgressRow row;
  row.epoch = report.epoch;
  row.cycle = global_cycle;
  row.env_steps = report.env_steps;
  row.episodes = report.episodes;
  row.updates = report.updates;
  if (report.evaluated) row.success_rate = report.success_rate;
  row.actor_loss = report.actor_loss;
  row.critic_loss = report.critic_loss;
  row.rnd_loss = report.rnd_loss;
  row.weight_mean = report.weight_mean;
  row.weight_max = report.weight_max;
  row.time_total_s = report.time_total_s;
  row.time_env_s = report.time_env_s;
  row.time_update_s = report.time_update_s;
  return row;
}

std::string ProgressLog::format_row(const ProgressRow& row) {
  std::string line;
  for (const std::int64_t count :
       {row.epoch, row.cycle, row.env_steps, row.episodes, row.updates}) {
    line += std::to_string(count);
    line += ',';
  }
  if (row.success_rate) append_general(line, *row.success_rate);  // empty: no evaluation
  for (const double value :
       {row.actor_loss, row.critic_loss, row.rnd_loss, row.weight_mean, row.weight_max}) {
    line += ',';
    append_general(line, value);
  }
  for (const double seconds : {row.time_total_s, row.time_env_s, row.time_update_s}) {
    line += ',';
    append_fixed3(line, seconds);
  }
  return line;
}

std::vector<ProgressRow> ProgressLog::read(const std::filesystem::path& path) {
  const std::string content = read_whole_file(path);
  const std::vector<Line> lines = complete_lines(content);
  if (lines.empty()) throw std::runtime_error(path.string() + ": no header line");
  const RowParser parser(path);
  parser.check_header(lines.front());
  std::vector<ProgressRow> rows;
  for (std::size_t k = 1; k < lines.size(); ++k) {
    if (lines[k].text.empty()) continue;
    rows.push_back(parser.parse(lines[k]));
  }
  return rows;
}

}  // namespace nsr::experiments
