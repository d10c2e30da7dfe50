// The collect step of a campaign (see campaign_collect.h).

#include "experiments/campaign_collect.h"

#include <fstream>
#include <set>
#include <sstream>
#include <stdexcept>
#include <system_error>

#include "experiments/progress_log.h"
#include "experiments/run_folder.h"
#include "io/atomic_file_writer.h"

namespace nsr::experiments {

namespace {

namespace fs = std::filesystem;

// The whole file at `path`; throws std::runtime_error naming it when it cannot be read.
std::string read_file(const fs::path& path) {
  std::ifstream file(path, std::ios::binary);
  if (!file) throw std::runtime_error(path.string() + ": cannot read");
  std::ostringstream text;
  text << file.rdbuf();
  if (file.bad()) throw std::runtime_error(path.string() + ": cannot read");
  return text.str();
}

// The file at `path`, or "" when it is not there.
std::string read_if_there(const fs::path& path) {
  std::error_code error;
  return fs::is_regular_file(path, error) ? read_file(path) : std::string();
}

// Writes `text` to `path` unless it already holds exactly that; returns whether it wrote.
bool write_if_changed(const fs::path& path, const std::string& text) {
  std::error_code error;
  if (fs::is_regular_file(path, error) && read_file(path) == text) return false;
  io::write_file_atomically(path, text);
  return true;
}

}  // namespace

// ---------------------------------------------------------------------------------------------
// Copying the finished runs
// ---------------------------------------------------------------------------------------------

const std::vector<std::string>& collected_run_files() {
  static const std::vector<std::string> files{"progress.csv", "config.yaml", "metadata.yaml"};
  return files;
}

fs::path collected_run_folder(const fs::path& results_folder, const std::string& figure,
                              const SweepPoint& point) {
  return results_folder / figure / point.config.name / ("seed" + std::to_string(point.config.seed));
}

std::string last_lines(const std::string& text, int count) {
  if (count <= 0 || text.empty()) return {};
  std::size_t start = text.size();
  if (text.back() == '\n') --start;  // the last line's own break
  for (int lines = 0; start > 0; --start)
    if (text[start - 1] == '\n' && ++lines == count) break;
  std::string tail = text.substr(start);
  if (tail.back() != '\n') tail += '\n';
  return tail;
}

std::vector<CollectedRun> collect_finished_runs(const std::vector<PlannedJob>& planned,
                                                const fs::path& results_folder) {
  std::vector<CollectedRun> collected;
  std::set<fs::path> seen;
  for (const PlannedJob& plan : planned) {
    for (const CampaignSweep& sweep : plan.sweeps) {
      for (const SweepPoint& point : sweep.points) {
        const RunFolder run(point.folder);
        if (!run.finished() || !seen.insert(point.folder).second) continue;
        CollectedRun copy;
        copy.from = point.folder;
        copy.to = collected_run_folder(results_folder, plan.job.figure, point);
        std::error_code error;
        fs::create_directories(copy.to, error);
        if (error)
          throw std::runtime_error(copy.to.string() + ": cannot create: " + error.message());
        for (const std::string& name : collected_run_files())
          copy.changed =
              write_if_changed(copy.to / name, read_file(point.folder / name)) || copy.changed;
        copy.changed =
            write_if_changed(copy.to / kCollectedLogName,
                             last_lines(read_if_there(run.log_file()), kCollectedLogLines)) ||
            copy.changed;
        collected.push_back(copy);
      }
    }
  }
  return collected;
}

bool collected_with_simulator(const fs::path& results_folder, const std::string& figure,
                              const SweepPoint& point, const std::string& simulator) {
  const fs::path folder = collected_run_folder(results_folder, figure, point);
  std::error_code error;
  for (const std::string& name : collected_run_files())
    if (!fs::is_regular_file(folder / name, error)) return false;
  // RunFolder reads the fingerprint line of the copied metadata.yaml as it does a run's.
  if (RunFolder(folder).recorded_simulator() != simulator) return false;
  try {
    ExperimentConfig collected = load_experiment_config((folder / "config.yaml").string());
    collected.runs_dir = point.config.runs_dir;  // where it ran is no setting of the run
    if (!differing_keys(collected, point.config).empty()) return false;
    const std::vector<ProgressRow> rows = ProgressLog::read(folder / "progress.csv");
    const std::int64_t cycles =
        std::int64_t(point.config.epochs) * std::int64_t(point.config.cycles_per_epoch);
    return !rows.empty() && rows.back().cycle + 1 == cycles;
  } catch (const std::exception&) {
    return false;  // an unreadable copy is no finished run
  }
}

// ---------------------------------------------------------------------------------------------
// The generated section of results/README.md
// ---------------------------------------------------------------------------------------------

std::string with_generated_section(const std::string& readme_text, const std::string& section,
                                   const std::string& where) {
  const std::string begin = std::string(kGeneratedBegin) + "\n";
  const std::string end = std::string(kGeneratedEnd) + "\n";
  std::string body = section;
  if (!body.empty() && body.back() != '\n') body += '\n';
  const std::size_t first = readme_text.find(kGeneratedBegin);
  const std::size_t last = readme_text.find(kGeneratedEnd);
  if (first == std::string::npos && last == std::string::npos) {
    std::string text = readme_text;
    if (!text.empty() && text.back() != '\n') text += '\n';
    if (!text.empty()) text += '\n';
    return text + begin + body + end;
  }
  if (first == std::string::npos || last == std::string::npos || last < first)
    throw std::runtime_error(where + ": the generated section's markers are broken (expected '" +
                             std::string(kGeneratedBegin) + "' and then '" + kGeneratedEnd +
                             "', each on its own line)");
  std::size_t after = last + std::string(kGeneratedEnd).size();
  if (after < readme_text.size() && readme_text[after] == '\n') ++after;
  return readme_text.substr(0, first) + begin + body + end + readme_text.substr(after);
}

void write_generated_section(const fs::path& readme, const std::string& section) {
  write_if_changed(readme, with_generated_section(read_if_there(readme), section, readme.string()));
}

}  // namespace nsr::experiments
