// The results of a training run for plots (see run_results.h).

#include "experiments/run_results.h"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <fstream>
#include <map>
#include <sstream>
#include <stdexcept>
#include <string_view>
#include <system_error>

#include "sim/printable_text.h"

namespace nsr::experiments {
namespace {

namespace fs = std::filesystem;

// ---------------------------------------------------------------------------------------------
// Text helpers
// ---------------------------------------------------------------------------------------------

// `text` without surrounding blanks and carriage returns.
std::string_view trimmed(std::string_view text) {
  const auto blank = [](char c) { return c == ' ' || c == '\t' || c == '\r'; };
  while (!text.empty() && blank(text.front())) text.remove_prefix(1);
  while (!text.empty() && blank(text.back())) text.remove_suffix(1);
  return text;
}

// The comma-separated fields of `line`, each trimmed.
std::vector<std::string_view> split_fields(std::string_view line) {
  std::vector<std::string_view> fields;
  while (true) {
    const std::size_t comma = line.find(',');
    fields.push_back(trimmed(line.substr(0, comma)));
    if (comma == std::string_view::npos) break;
    line.remove_prefix(comma + 1);
  }
  return fields;
}

// The whole file at `path`; throws std::runtime_error "FILE: cannot read" when unreadable.
std::string read_text(const fs::path& path) {
  std::error_code ec;
  if (!fs::is_regular_file(path, ec)) {
    throw std::runtime_error(path.string() + ": cannot read (no such file)");
  }
  std::ifstream file(path, std::ios::binary);
  std::ostringstream text;
  text << file.rdbuf();
  if (!file) throw std::runtime_error(path.string() + ": cannot read");
  return text.str();
}

// ---------------------------------------------------------------------------------------------
// progress.csv
// ---------------------------------------------------------------------------------------------

// Where the needed columns are in a progress.csv.
struct ProgressColumns {
  std::size_t count = 0;  // fields per row
  std::size_t epoch = 0;
  std::size_t cycle = 0;
  std::size_t env_steps = 0;
  std::size_t success_rate = 0;
  std::size_t time_total_s = 0;
};

// Reads the rows of a progress.csv into `run`, reporting errors as "FILE:LINE: ...".
class ProgressReader {
 public:
  explicit ProgressReader(fs::path path) : path_(std::move(path)) {}

  // Parses the file into `run`.evaluations and `run`.final_time_total_s.
  void read(RunResults& run) {
    const std::string text = read_text(path_);
    std::string_view rest = text;
    bool have_header = false;
    while (!rest.empty()) {
      ++line_number_;
      const std::size_t end = rest.find('\n');
      const bool terminated = end != std::string_view::npos;
      const std::string_view line = rest.substr(0, end);
      rest.remove_prefix(terminated ? end + 1 : rest.size());
      if (trimmed(line).empty()) continue;
      if (!have_header) {
        parse_header(line);
        have_header = true;
        continue;
      }
      const std::vector<std::string_view> fields = split_fields(line);
      if (fields.size() != columns_.count) {
        if (!terminated) break;  // the partial last line of a writer that was cut off
        fail("expected " + std::to_string(columns_.count) + " comma-separated fields, got " +
             std::to_string(fields.size()));
      }
      parse_row(fields, run);
    }
    if (!have_header) {
      throw std::runtime_error(path_.string() + ": empty file (no header line)");
    }
  }

 private:
  // Throws "FILE:LINE: message".
  [[noreturn]] void fail(const std::string& message) const {
    throw std::runtime_error(path_.string() + ":" + std::to_string(line_number_) + ": " +
                             sim::printable_text(message));  // it may quote the file's text
  }

  // Finds the needed columns in the header line.
  void parse_header(std::string_view line) {
    const std::vector<std::string_view> names = split_fields(line);
    std::map<std::string_view, std::size_t> index;
    for (std::size_t i = 0; i < names.size(); ++i) {
      if (!index.emplace(names[i], i).second) {
        fail("column '" + std::string(names[i]) + "' appears twice in the header");
      }
    }
    const auto find = [&](std::string_view name) {
      const auto it = index.find(name);
      if (it == index.end()) fail("the header has no column '" + std::string(name) + "'");
      return it->second;
    };
    columns_.count = names.size();
    columns_.epoch = find("epoch");
    columns_.cycle = find("cycle");
    columns_.env_steps = find("env_steps");
    columns_.success_rate = find("success_rate");
    columns_.time_total_s = find("time_total_s");
  }

  // The integer in column `name`.
  std::int64_t integer(std::string_view field, std::string_view name) const {
    std::int64_t value = 0;
    const auto [end, ec] = std::from_chars(field.data(), field.data() + field.size(), value);
    if (ec != std::errc() || end != field.data() + field.size() || field.empty()) {
      fail("column '" + std::string(name) + "': expected an integer, got '" + std::string(field) +
           "'");
    }
    return value;
  }

  // The finite number in column `name`.
  double number(std::string_view field, std::string_view name) const {
    double value = 0.0;
    const auto [end, ec] = std::from_chars(field.data(), field.data() + field.size(), value);
    if (ec != std::errc() || end != field.data() + field.size() || field.empty() ||
        !std::isfinite(value)) {
      fail("column '" + std::string(name) + "': expected a finite number, got '" +
           std::string(field) + "'");
    }
    return value;
  }

  // Parses one data row.
  void parse_row(const std::vector<std::string_view>& fields, RunResults& run) const {
    EvaluationPoint point;
    point.epoch = integer(fields[columns_.epoch], "epoch");
    point.cycle = integer(fields[columns_.cycle], "cycle");
    point.env_steps = integer(fields[columns_.env_steps], "env_steps");
    point.time_total_s = number(fields[columns_.time_total_s], "time_total_s");
    run.final_time_total_s = point.time_total_s;
    const std::string_view success = fields[columns_.success_rate];
    if (success.empty()) return;
    point.success_rate = number(success, "success_rate");
    run.evaluations.push_back(point);
  }

  fs::path path_;            // the file
  int line_number_ = 0;      // 1-based number of the line being parsed
  ProgressColumns columns_;  // from the header
};

// ---------------------------------------------------------------------------------------------
// config.yaml
// ---------------------------------------------------------------------------------------------

// "FILE:LINE: " for a YAML node (just "FILE: " when the node has no position).
std::string where(const fs::path& path, const YAML::Node& node) {
  const YAML::Mark mark = node.Mark();
  if (mark.line < 0) return path.string() + ": ";
  return path.string() + ":" + std::to_string(mark.line + 1) + ": ";
}

// The string value of `key`; throws when it is missing (and `required`) or not a scalar.
std::optional<std::string> string_key(const fs::path& path, const YAML::Node& config,
                                      const std::string& key, bool required) {
  const YAML::Node node = config[key];
  if (!node.IsDefined() || node.IsNull()) {
    if (required) throw std::runtime_error(path.string() + ": no '" + key + "' key");
    return std::nullopt;
  }
  if (!node.IsScalar() || node.Scalar().empty()) {
    throw std::runtime_error(where(path, node) + "key '" + key + "': expected a non-empty string");
  }
  return node.Scalar();
}

// The seed of a folder named seed<k>, if it is one.
std::optional<std::int64_t> seed_of_folder_name(const fs::path& folder) {
  const std::string name = folder.filename().string();
  if (name.size() <= 4 || name.rfind("seed", 0) != 0) return std::nullopt;
  std::int64_t seed = 0;
  const char* first = name.data() + 4;
  const char* last = name.data() + name.size();
  const auto [end, ec] = std::from_chars(first, last, seed);
  if (ec != std::errc() || end != last) return std::nullopt;
  return seed;
}

// Reads name, method (the label when set), task and seed from config.yaml into `run`.
void read_config(const fs::path& folder, RunResults& run) {
  const fs::path path = folder / "config.yaml";
  const std::string text = read_text(path);
  YAML::Node config;
  try {
    config = YAML::Load(text);
  } catch (const YAML::Exception& e) {
    throw std::runtime_error(
        path.string() + ":" + std::to_string(e.mark.line + 1) + ": " +
        sim::printable_text(e.msg));  // yaml-cpp's may quote a control character
  }
  if (!config.IsMap()) throw std::runtime_error(path.string() + ": expected a map of keys");
  // The curve a run belongs to: its label, or its method when it has none.
  run.method = *string_key(path, config, "method", true);
  // (an empty label, as to_yaml writes an unset one, means none)
  if (const YAML::Node label = config["label"]; label.IsScalar() && !label.Scalar().empty())
    run.method = label.Scalar();
  run.task = *string_key(path, config, "task", true);
  fs::path absolute = fs::absolute(folder).lexically_normal();
  if (!absolute.has_filename()) absolute = absolute.parent_path();  // a trailing '/'
  run.name =
      string_key(path, config, "name", false).value_or(absolute.parent_path().filename().string());

  const YAML::Node seed = config["seed"];
  if (seed.IsDefined() && !seed.IsNull()) {
    try {
      run.seed = seed.as<std::int64_t>();
    } catch (const YAML::Exception&) {
      throw std::runtime_error(where(path, seed) + "key 'seed': expected an integer");
    }
  } else if (const auto from_name = seed_of_folder_name(absolute)) {
    run.seed = *from_name;
  } else {
    throw std::runtime_error(path.string() +
                             ": no 'seed' key (and the folder is not named seed<k>)");
  }
}

}  // namespace

// ---------------------------------------------------------------------------------------------
// One run
// ---------------------------------------------------------------------------------------------

RunResults read_run_results(const fs::path& folder) {
  RunResults run;
  run.folder = folder;
  read_config(folder, run);
  ProgressReader(folder / "progress.csv").read(run);
  return run;
}

// ---------------------------------------------------------------------------------------------
// Finding runs
// ---------------------------------------------------------------------------------------------

bool is_run_folder(const fs::path& folder) {
  std::error_code ec;
  return fs::is_regular_file(folder / "progress.csv", ec) &&
         fs::is_regular_file(folder / "config.yaml", ec);
}

std::vector<fs::path> find_run_folders(const fs::path& root) {
  std::error_code ec;
  if (!fs::is_directory(root, ec)) {
    throw std::runtime_error("'" + root.string() + "' is not a directory");
  }
  if (is_run_folder(root)) return {root};
  std::vector<fs::path> folders;
  fs::recursive_directory_iterator it(root, fs::directory_options::skip_permission_denied, ec);
  if (ec) throw std::runtime_error("cannot list '" + root.string() + "': " + ec.message());
  for (const fs::recursive_directory_iterator end; it != end; it.increment(ec)) {
    if (ec) throw std::runtime_error("cannot list '" + root.string() + "': " + ec.message());
    if (it->symlink_status(ec).type() != fs::file_type::directory) continue;
    if (is_run_folder(it->path())) {
      folders.push_back(it->path());
      it.disable_recursion_pending();
    }
  }
  std::sort(folders.begin(), folders.end());
  return folders;
}

// ---------------------------------------------------------------------------------------------
// x axis
// ---------------------------------------------------------------------------------------------

void learning_curve(const RunResults& run, XAxis axis, std::vector<std::int64_t>& x,
                    std::vector<double>& success_rate) {
  std::map<std::int64_t, double> by_x;  // later evaluations at the same x replace earlier ones
  for (const EvaluationPoint& point : run.evaluations) {
    std::int64_t key = 0;
    switch (axis) {
      case XAxis::kCycles:
        key = point.cycle + 1;
        break;
      case XAxis::kEpochs:
        key = point.epoch + 1;
        break;
      case XAxis::kEnvSteps:
        key = point.env_steps;
        break;
    }
    by_x[key] = point.success_rate;
  }
  x.clear();
  success_rate.clear();
  for (const auto& [key, value] : by_x) {
    x.push_back(key);
    success_rate.push_back(value);
  }
}

}  // namespace nsr::experiments
