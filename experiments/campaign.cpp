// A results campaign's job list and its runs (see campaign.h).

#include "experiments/campaign.h"

#include <yaml-cpp/yaml.h>

#include <map>
#include <set>
#include <system_error>

#include "experiments/experiment_config.h"
#include "experiments/paper_profile.h"
#include "experiments/progress_log.h"
#include "experiments/run_folder.h"

namespace nsr::experiments {

namespace {

namespace fs = std::filesystem;

// The keys a job may have.
const std::vector<std::string>& job_keys() {
  static const std::vector<std::string> keys{"figure", "configs",   "profile",
                                             "seeds",  "overrides", "reference"};
  return keys;
}

// "a, b and c".
std::string listed(const std::vector<std::string>& items) {
  std::string text;
  for (std::size_t i = 0; i < items.size(); ++i)
    text += (i == 0 ? "" : i + 1 == items.size() ? " and " : ", ") + items[i];
  return text;
}

// ---------------------------------------------------------------------------------------------
// Reading the file
// ---------------------------------------------------------------------------------------------

// Reads one job list file, reporting errors as "FILE:LINE: ...".
class CampaignReader {
 public:
  CampaignReader(fs::path file, fs::path project_folder)
      : file_(std::move(file)), project_(std::move(project_folder)) {}

  // The whole file.
  Campaign read() {
    YAML::Node root;
    try {
      root = YAML::LoadFile(file_.string());
    } catch (const YAML::BadFile&) {
      throw CampaignError(file_.string() + ": cannot read the job list");
    } catch (const YAML::Exception& e) {
      throw CampaignError(file_.string() + ":" + std::to_string(e.mark.line + 1) + ": " + e.msg);
    }
    if (!root.IsMap()) throw CampaignError(file_.string() + ": expected a map with the key 'jobs'");
    for (const auto& entry : root)
      if (entry.first.Scalar() != "jobs")
        fail(entry.first, "unknown key '" + entry.first.Scalar() + "' (the file has only 'jobs')");
    const YAML::Node jobs = root["jobs"];
    if (!jobs.IsDefined() || jobs.IsNull()) throw CampaignError(file_.string() + ": no 'jobs'");
    if (!jobs.IsSequence() || jobs.size() == 0)
      fail(jobs, "key 'jobs': expected a list of jobs (- figure: ...)");
    Campaign campaign;
    campaign.file = file_;
    for (std::size_t i = 0; i < jobs.size(); ++i) campaign.jobs.push_back(read_job(jobs[i], i + 1));
    check_figures(campaign);
    return campaign;
  }

 private:
  // The line of `node`, 1-based (0 when unknown).
  static int line_of(const YAML::Node& node) { return node.Mark().line + 1; }

  // Throws "FILE:LINE: message" at `node`.
  [[noreturn]] void fail(const YAML::Node& node, const std::string& message) const {
    throw CampaignError(file_.string() + ":" + std::to_string(line_of(node)) + ": " + message);
  }

  // The non-empty scalar of `key` in `job` (`what` names the job in messages).
  std::string scalar(const YAML::Node& job, const std::string& key, const std::string& what) const {
    const YAML::Node node = job[key];
    if (!node.IsScalar() || node.Scalar().empty())
      fail(node.IsDefined() ? node : job, what + ": key '" + key + "': expected a single value");
    return node.Scalar();
  }

  // Job `number` of the list.
  CampaignJob read_job(const YAML::Node& node, std::size_t number) const {
    std::string what = "job " + std::to_string(number);
    if (!node.IsMap()) fail(node, what + ": expected a map of keys (figure, profile, seeds, ...)");
    for (const auto& entry : node) {
      const std::string key = entry.first.Scalar();
      bool known = false;
      for (const std::string& candidate : job_keys()) known = known || candidate == key;
      if (!known)
        fail(entry.first, what + ": unknown key '" + key + "' (known: " + listed(job_keys()) + ")");
    }
    for (const std::string required : {"figure", "profile", "seeds"})
      if (!node[required].IsDefined())
        fail(node, what + ": no '" + required + "' (every job names a figure, profile and seeds)");

    CampaignJob job;
    job.line = line_of(node);
    job.figure = scalar(node, "figure", what);
    if (folder_safe(job.figure) != job.figure ||
        job.figure.find_first_not_of('.') == std::string::npos)
      fail(node["figure"], what + ": key 'figure': '" + job.figure +
                               "' is not a folder name (letters, digits, '_', '.', '+', '-')");
    what += " (" + job.figure + ")";

    // The configs: files or folders of them, relative to the project.
    std::vector<std::pair<std::string, YAML::Node>> named;
    const YAML::Node configs = node["configs"];
    if (!configs.IsDefined() || configs.IsNull()) {
      named.emplace_back((fs::path("experiments") / "paper" / job.figure).string(), node["figure"]);
    } else if (configs.IsScalar()) {
      named.emplace_back(configs.Scalar(), configs);
    } else if (configs.IsSequence() && configs.size() > 0) {
      for (const YAML::Node& item : configs) {
        if (!item.IsScalar() || item.Scalar().empty())
          fail(item, what + ": key 'configs': expected config files or folders");
        named.emplace_back(item.Scalar(), item);
      }
    } else {
      fail(configs, what + ": key 'configs': expected a config file or folder, or a list of them");
    }
    for (const auto& [name, at] : named) {
      const fs::path path = fs::path(name).is_absolute() ? fs::path(name) : project_ / name;
      std::error_code error;
      if (fs::is_directory(path, error)) {
        const std::vector<fs::path> found = configs_in(path);
        if (found.empty()) fail(at, what + ": no *.yaml configs in " + path.string());
        job.configs.insert(job.configs.end(), found.begin(), found.end());
      } else if (fs::is_regular_file(path, error)) {
        job.configs.push_back(path);
      } else {
        fail(at, what + ": no config file or folder " + path.string());
      }
    }

    // The profile's keys, then the job's overrides.
    job.profile = scalar(node, "profile", what);
    const fs::path profile_file = paper_profile_file(job.profile);
    if (profile_file.empty())
      fail(node["profile"], what + ": key 'profile': unknown profile '" + job.profile +
                                "' (known: " + listed(paper_names(true)) + ")");
    try {
      job.overrides = read_paper_profile(profile_file).overrides;
    } catch (const std::runtime_error& e) {
      fail(node["profile"], what + ": " + e.what());
    }
    const YAML::Node overrides = node["overrides"];
    if (overrides.IsDefined() && !overrides.IsNull()) {
      if (!overrides.IsMap())
        fail(overrides, what + ": key 'overrides': expected a map of config keys (epochs: 20)");
      for (const auto& entry : overrides) {
        const std::string key = entry.first.Scalar();
        if (key == "seed" || key == "runs_dir")
          fail(entry.first, what + ": overrides: '" + key + "' is set by the campaign (" +
                                (key == "seed" ? "use 'seeds'" : "use --runs-dir") + ")");
        if (!entry.second.IsScalar())
          fail(entry.second, what + ": overrides: key '" + key + "': expected a single value");
        job.overrides.push_back(key + "=" + entry.second.Scalar());
      }
    }

    job.seeds = scalar(node, "seeds", what);
    try {
      parse_seed_spec(job.seeds);
    } catch (const SweepError& e) {
      fail(node["seeds"], what + ": key 'seeds': " + std::string(e.what()).substr(9));
    }

    if (node["reference"].IsDefined()) {
      const std::string name = scalar(node, "reference", what);
      const std::optional<PublishedSource> source = published_source_named(name);
      if (!source)
        fail(node["reference"],
             what + ": key 'reference': expected nsr, tianhongdai or none, got '" + name + "'");
      job.reference = *source;
    }
    return job;
  }

  // Jobs of one figure must agree on the profile and the reference.
  void check_figures(const Campaign& campaign) const {
    std::map<std::string, const CampaignJob*> first;
    for (const CampaignJob& job : campaign.jobs) {
      const auto [it, inserted] = first.emplace(job.figure, &job);
      if (inserted) continue;
      const CampaignJob& other = *it->second;
      const std::string where = file_.string() + ":" + std::to_string(job.line) + ": ";
      if (other.profile != job.profile)
        throw CampaignError(where + "figure '" + job.figure + "': profile " + job.profile +
                            ", but the job at line " + std::to_string(other.line) + " has " +
                            other.profile + " (one figure, one profile: name the figure apart)");
      if (other.reference != job.reference)
        throw CampaignError(where + "figure '" + job.figure + "': reference " +
                            published_source_name(job.reference) + ", but the job at line " +
                            std::to_string(other.line) + " has " +
                            published_source_name(other.reference));
    }
  }

  fs::path file_;     // the job list
  fs::path project_;  // relative config paths start here
};

}  // namespace

// ---------------------------------------------------------------------------------------------
// The job list
// ---------------------------------------------------------------------------------------------

Campaign load_campaign(const fs::path& file, const fs::path& project_folder) {
  return CampaignReader(file, project_folder).read();
}

std::vector<CampaignFigure> campaign_figures(const Campaign& campaign) {
  std::vector<CampaignFigure> figures;
  std::set<std::string> seen;
  for (const CampaignJob& job : campaign.jobs)
    if (seen.insert(job.figure).second)
      figures.push_back(CampaignFigure{job.figure, job.profile, job.reference});
  return figures;
}

// ---------------------------------------------------------------------------------------------
// The runs
// ---------------------------------------------------------------------------------------------

std::vector<PlannedJob> plan_campaign(const Campaign& campaign, const fs::path& runs_folder) {
  const fs::path runs = fs::absolute(runs_folder).lexically_normal();
  std::vector<PlannedJob> planned;
  // Every run folder seen so far: the job that planned it first and its config.
  std::map<fs::path, std::pair<const CampaignJob*, const SweepPoint*>> owner;
  for (std::size_t j = 0; j < campaign.jobs.size(); ++j) {
    const CampaignJob& job = campaign.jobs[j];
    const std::string where = campaign.file.string() + ":" + std::to_string(job.line) + ": job " +
                              std::to_string(j + 1) + " (" + job.figure + "): ";
    PlannedJob plan;
    plan.job = job;
    for (const fs::path& config : job.configs) {
      CampaignSweep sweep;
      sweep.config = config;
      sweep.seeds = job.seeds;
      sweep.overrides = job.overrides;
      sweep.overrides.push_back("runs_dir=" + yaml_quoted((runs / job.figure).string()));
      try {
        sweep.points = plan_sweep(config.string(), parse_seed_spec(job.seeds), {}, sweep.overrides);
      } catch (const std::runtime_error& e) {  // ConfigError, SweepError
        throw CampaignError(where + e.what());
      }
      plan.sweeps.push_back(std::move(sweep));
    }
    planned.push_back(std::move(plan));
  }
  // One run folder, one set of settings.
  for (const PlannedJob& plan : planned) {
    for (const CampaignSweep& sweep : plan.sweeps) {
      for (const SweepPoint& point : sweep.points) {
        const auto [it, inserted] = owner.emplace(point.folder, std::pair(&plan.job, &point));
        if (inserted) continue;
        const std::vector<std::string> keys =
            differing_keys(it->second.second->config, point.config);
        if (keys.empty()) continue;
        throw CampaignError(campaign.file.string() + ":" + std::to_string(plan.job.line) +
                            ": the run " + point.folder.string() + " is also the job's at line " +
                            std::to_string(it->second.first->line) + ", with other " +
                            listed(keys) + " (give one of them another figure name)");
      }
    }
  }
  return planned;
}

CampaignRunStatus campaign_run_status(const SweepPoint& point) {
  const RunFolder folder(point.folder);
  CampaignRunStatus status;
  status.epochs = point.config.epochs;
  std::error_code error;
  if (folder.finished()) {
    status.state = CampaignRunState::kFinished;
  } else if (fs::exists(folder.config_file(), error)) {
    status.state = CampaignRunState::kInProgress;
  } else {
    return status;
  }
  try {
    const std::vector<ProgressRow> rows = ProgressLog::read(folder.progress_file());
    if (!rows.empty()) {
      status.epochs_done = (rows.back().cycle + 1) / point.config.cycles_per_epoch;
      status.time_total_s = rows.back().time_total_s;
    }
  } catch (const std::exception&) {
    // No readable progress yet: no rows.
  }
  return status;
}

}  // namespace nsr::experiments
