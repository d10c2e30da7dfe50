// The comparison tables of a campaign's figure (see comparison_table.h).

#include "experiments/comparison_table.h"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cstdio>
#include <map>
#include <set>
#include <stdexcept>
#include <system_error>
#include <utility>

#include "experiments/run_results.h"

namespace nsr::experiments {

namespace {

namespace fs = std::filesystem;

// ---------------------------------------------------------------------------------------------
// One run
// ---------------------------------------------------------------------------------------------

// What the tables take from one run folder.
struct RunFacts {
  RunResults results;                            // config.yaml and progress.csv
  std::map<std::int64_t, double> time_at_epoch;  // epochs done -> time_total_s at its evaluation
  std::string cpu = "unknown";                   // "MODEL (N CPUs)" from metadata.yaml
  std::string commit = "unknown";                // short commit, "-dirty" appended when dirty
};

// The scalar of `key` in `metadata`, or "" when it is missing or not a scalar.
std::string scalar_of(const YAML::Node& metadata, const std::string& key) {
  const YAML::Node node = metadata[key];
  return node.IsScalar() ? node.Scalar() : std::string();
}

// Reads the run at `folder`. Throws std::runtime_error naming the file that is malformed.
RunFacts read_run_facts(const fs::path& folder) {
  RunFacts facts;
  facts.results = read_run_results(folder);
  for (const EvaluationPoint& point : facts.results.evaluations)
    facts.time_at_epoch[point.epoch + 1] = point.time_total_s;  // the epoch's last evaluation

  const fs::path file = folder / "metadata.yaml";
  std::error_code error;
  if (!fs::is_regular_file(file, error)) return facts;
  YAML::Node metadata;
  try {
    metadata = YAML::LoadFile(file.string());
  } catch (const YAML::Exception& e) {
    throw std::runtime_error(file.string() + ":" + std::to_string(e.mark.line + 1) + ": " + e.msg);
  }
  if (!metadata.IsMap()) throw std::runtime_error(file.string() + ": expected a map of keys");
  if (const std::string cpu = scalar_of(metadata, "cpu"); !cpu.empty()) {
    const std::string count = scalar_of(metadata, "cpu_count");
    facts.cpu = cpu + (count.empty() ? "" : " (" + count + " CPUs)");
  }
  if (const std::string commit = scalar_of(metadata, "git_commit"); !commit.empty())
    facts.commit =
        commit.substr(0, 10) + (scalar_of(metadata, "git_dirty") == "true" ? "-dirty" : "");
  return facts;
}

// Adds `value` to `values` unless it is there.
void add_distinct(std::vector<std::string>& values, const std::string& value) {
  if (std::find(values.begin(), values.end(), value) == values.end()) values.push_back(value);
}

// The IQM of `values` (which must not be empty).
double iqm_of(std::vector<double> values) { return interquartile_mean(values); }

// ---------------------------------------------------------------------------------------------
// Markdown helpers
// ---------------------------------------------------------------------------------------------

// `value` with two decimals.
std::string two_decimals(double value) {
  char text[32];
  std::snprintf(text, sizeof text, "%.2f", value);
  return text;
}

// A published point as read off: "0.52" or "0.05–0.14".
std::string reference_text(const PublishedPoint& point) {
  if (point.low == point.high) return two_decimals(point.low);
  return two_decimals(point.low) + "–" + two_decimals(point.high);
}

// "epoch 31 (33 min)" or "not reached (by epoch 50)".
std::string milestone_text(const std::optional<Milestone>& milestone, std::int64_t last_epoch) {
  if (!milestone) return "not reached (by epoch " + std::to_string(last_epoch) + ")";
  return "epoch " + std::to_string(milestone->epoch) + " (" +
         duration_text(milestone->wall_clock_s) + ")";
}

// `items` joined by "; ".
std::string joined(const std::vector<std::string>& items) {
  std::string text;
  for (const std::string& item : items) text += (text.empty() ? "" : "; ") + item;
  return text;
}

// `text` safe in a markdown table cell ('|' escaped).
std::string cell(const std::string& text) {
  std::string safe;
  for (const char c : text) {
    if (c == '|') safe += '\\';
    safe += c;
  }
  return safe;
}

}  // namespace

// ---------------------------------------------------------------------------------------------
// The numbers
// ---------------------------------------------------------------------------------------------

FigureComparison compare_figure(const std::vector<fs::path>& run_folders, PublishedSource reference,
                                const BootstrapSettings& bootstrap) {
  std::vector<RunFacts> runs;
  for (const fs::path& folder : run_folders) runs.push_back(read_run_facts(folder));

  // The IQM and its interval at every epoch of every curve.
  std::vector<SeedCurve> curves;
  for (const RunFacts& run : runs) {
    SeedCurve curve{run.results.task, run.results.method, {}, {}};
    learning_curve(run.results, XAxis::kEpochs, curve.x, curve.value);
    curves.push_back(std::move(curve));
  }
  AggregationSettings settings;
  settings.statistic = SeedStatistic::kIqmBootstrap;
  settings.bootstrap = bootstrap;
  const std::vector<AggregatePoint> points = aggregate_curves(curves, settings);

  // The groups: (task, curve) -> its runs and its points by epoch.
  std::map<std::pair<std::string, std::string>, std::vector<const RunFacts*>> group_runs;
  for (const RunFacts& run : runs)
    group_runs[{run.results.task, run.results.method}].push_back(&run);
  std::map<std::pair<std::string, std::string>, std::map<std::int64_t, const AggregatePoint*>>
      group_points;
  for (const AggregatePoint& point : points)
    group_points[{point.task, point.method}][point.x] = &point;

  FigureComparison comparison;
  for (const auto& [key, members] : group_runs) {
    CurveSummary summary;
    summary.task = key.first;
    summary.curve = key.second;
    summary.runs = int(members.size());
    std::vector<double> times;
    for (const RunFacts* run : members) {
      if (run->results.final_time_total_s) times.push_back(*run->results.final_time_total_s);
      add_distinct(summary.cpus, run->cpu);
      add_distinct(summary.commits, run->commit);
    }
    if (!times.empty()) {
      summary.time_mean_s = mean(times);
      summary.time_min_s = *std::min_element(times.begin(), times.end());
      summary.time_max_s = *std::max_element(times.begin(), times.end());
    }
    const auto found = group_points.find(key);
    if (found == group_points.end()) {  // no evaluation yet
      comparison.curves.push_back(summary);
      continue;
    }
    const std::map<std::int64_t, const AggregatePoint*>& by_epoch = found->second;
    summary.last_epoch = by_epoch.rbegin()->first;

    // The milestones: the first epoch whose IQM reaches the threshold.
    const auto milestone = [&](double threshold) -> std::optional<Milestone> {
      for (const auto& [epoch, point] : by_epoch) {
        if (point->value < threshold) continue;
        std::vector<double> seed_times;
        for (const RunFacts* run : members)
          if (const auto it = run->time_at_epoch.find(epoch); it != run->time_at_epoch.end())
            seed_times.push_back(it->second);
        return Milestone{epoch, seed_times.empty() ? 0.0 : iqm_of(seed_times)};
      }
      return std::nullopt;
    };
    summary.half = milestone(0.5);
    summary.ninety = milestone(0.9);
    comparison.curves.push_back(summary);

    // The epochs of the table.
    std::set<std::int64_t> epochs(kTableEpochs.begin(), kTableEpochs.end());
    for (const int epoch : published_epochs(reference, key.first, key.second)) epochs.insert(epoch);
    epochs.insert(summary.last_epoch);
    for (const std::int64_t epoch : epochs) {
      const auto it = by_epoch.find(epoch);
      if (it == by_epoch.end()) continue;
      EpochComparison row;
      row.task = key.first;
      row.curve = key.second;
      row.epoch = epoch;
      row.n_seeds = it->second->n_seeds;
      row.iqm = it->second->value;
      row.low = it->second->low;
      row.high = it->second->high;
      row.reference = published_point(reference, key.first, key.second, int(epoch));
      if (row.reference)
        row.inside = row.reference->low <= row.high && row.reference->high >= row.low;
      comparison.epochs.push_back(row);
    }
  }
  return comparison;
}

// ---------------------------------------------------------------------------------------------
// The markdown
// ---------------------------------------------------------------------------------------------

std::string duration_text(double seconds) {
  char text[32];
  if (seconds < 120.0) {
    std::snprintf(text, sizeof text, "%.1f s", seconds);
  } else if (seconds < 600.0) {
    std::snprintf(text, sizeof text, "%.1f min", seconds / 60.0);
  } else if (seconds < 2 * 3600.0) {
    std::snprintf(text, sizeof text, "%.0f min", seconds / 60.0);
  } else {
    std::snprintf(text, sizeof text, "%.1f h", seconds / 3600.0);
  }
  return text;
}

std::string figure_markdown(const CampaignFigure& figure, const FigureComparison& comparison,
                            const std::string& image, const std::string& note) {
  std::string text = "### " + figure.name + "\n\n";
  if (!note.empty()) text += note + " ";
  text += "Profile `" + figure.profile +
          "`; reference: " + published_source_description(figure.reference) + ".\n\n";
  if (comparison.curves.empty()) return text + "No finished run collected yet.\n";
  const std::string svg = image.substr(0, image.rfind('.')) + ".svg";
  text += "![" + figure.name + "](" + image + ")\n\n";
  text += "Plot: [PNG](" + image + "), [SVG](" + svg +
          "); IQM per epoch over seeds with its 95 % "
          "interval.\n\n";

  text += "| task | curve | seeds | wall-clock per run | IQM ≥ 0.5 | IQM ≥ 0.9 | CPU | commit |\n";
  text += "|---|---|---|---|---|---|---|---|\n";
  for (const CurveSummary& curve : comparison.curves) {
    std::string wall = "–";
    if (curve.time_mean_s) {
      wall = duration_text(*curve.time_mean_s);
      if (curve.runs > 1)
        wall +=
            " (" + duration_text(curve.time_min_s) + " – " + duration_text(curve.time_max_s) + ")";
    }
    text += "| " + cell(curve.task) + " | " + cell(curve.curve) + " | " +
            std::to_string(curve.runs) + " | " + wall + " | " +
            milestone_text(curve.half, curve.last_epoch) + " | " +
            milestone_text(curve.ninety, curve.last_epoch) + " | " + cell(joined(curve.cpus)) +
            " | " + cell(joined(curve.commits)) + " |\n";
  }

  text += "\n| task | curve | epoch | seeds | IQM | 95 % interval | reference | inside |\n";
  text += "|---|---|---|---|---|---|---|---|\n";
  for (const EpochComparison& row : comparison.epochs) {
    text += "| " + cell(row.task) + " | " + cell(row.curve) + " | " + std::to_string(row.epoch) +
            " | " + std::to_string(row.n_seeds) + " | " + two_decimals(row.iqm) + " | [" +
            two_decimals(row.low) + ", " + two_decimals(row.high) + "] | " +
            (row.reference ? reference_text(*row.reference) : "–") + " | " +
            (row.inside ? (*row.inside ? "yes" : "no") : "–") + " |\n";
  }
  return text;
}

std::string push_headline_markdown(const std::vector<CampaignFigure>& figures,
                                   const std::vector<FigureComparison>& comparisons) {
  std::string rows;
  for (std::size_t f = 0; f < figures.size() && f < comparisons.size(); ++f)
    for (const CurveSummary& curve : comparisons[f].curves)
      if (curve.task == "FetchPush")
        rows += "| " + cell(figures[f].name) + " | " + cell(curve.curve) + " | " +
                std::to_string(curve.runs) + " | " +
                milestone_text(curve.ninety, curve.last_epoch) + " | " +
                milestone_text(curve.half, curve.last_epoch) + " | " + cell(joined(curve.cpus)) +
                " |\n";
  if (rows.empty()) return {};
  return "### Time to 0.9 on FetchPush\n\n"
         "The first epoch at which the IQM over seeds reaches 0.9 (and 0.5), with the wall-clock "
         "then; no one publishes time-to-0.9 on FetchPush.\n\n"
         "| figure | curve | seeds | IQM ≥ 0.9 | IQM ≥ 0.5 | CPU |\n"
         "|---|---|---|---|---|---|\n" +
         rows;
}

}  // namespace nsr::experiments
