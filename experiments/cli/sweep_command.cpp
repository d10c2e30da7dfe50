#include "experiments/cli/sweep_command.h"

#include <fcntl.h>
#include <sys/prctl.h>
#include <sys/types.h>
#include <sys/wait.h>
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <atomic>
#include <cerrno>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <cstring>
#include <ctime>
#include <filesystem>
#include <ostream>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include "experiments/cli/arguments.h"
#include "experiments/cli/stop_on_interrupt.h"
#include "experiments/cli/train_command.h"
#include "experiments/experiment_config.h"
#include "experiments/run_folder.h"
#include "experiments/sweep.h"
#include "sim/simulator_fingerprint.h"

extern char** environ;  // the process's environment (POSIX)

namespace nsr::cli {

namespace {

using Clock = std::chrono::steady_clock;

// The run's output file in its folder.
constexpr const char* kSweepLogName = "sweep.log";

// ---------------------------------------------------------------------------------------------
// Child processes
// ---------------------------------------------------------------------------------------------

// Whether an environment entry "NAME=value" belongs to an MPI launcher (Open MPI, PMIx, PMI):
// a child with these would take itself for an MPI rank.
bool is_mpi_variable(const char* entry) {
  for (const char* prefix : {"OMPI_", "PMIX_", "PMI_"})
    if (std::strncmp(entry, prefix, std::strlen(prefix)) == 0) return true;
  return false;
}

// This process's environment without the MPI launcher's variables.
std::vector<std::string> child_environment() {
  std::vector<std::string> entries;
  for (char** entry = environ; entry && *entry; ++entry)
    if (!is_mpi_variable(*entry)) entries.emplace_back(*entry);
  return entries;
}

// Null-terminated pointers to `words` (which must outlive them).
std::vector<char*> c_strings(std::vector<std::string>& words) {
  std::vector<char*> pointers;
  for (std::string& word : words) pointers.push_back(word.data());
  pointers.push_back(nullptr);
  return pointers;
}

// `words` joined by blanks, each quoted for a POSIX shell when it needs it.
std::string shell_words(const std::vector<std::string>& words) {
  std::string line;
  for (const std::string& word : words) {
    const bool plain = !word.empty() && word.find_first_not_of(
                                            "abcdefghijklmnopqrstuvwxyzABCDEFGHIJKLMNOPQRSTUVWXYZ"
                                            "0123456789._+-=/,:@") == std::string::npos;
    std::string quoted = "'";
    for (const char c : word) quoted += c == '\'' ? std::string("'\\''") : std::string(1, c);
    line += (line.empty() ? "" : " ") + (plain ? word : quoted + "'");
  }
  return line;
}

// The local time now, "2024-05-01 12:34:56".
std::string now_text() {
  const std::time_t now = std::time(nullptr);
  std::tm local{};
  localtime_r(&now, &local);
  char text[64];
  std::strftime(text, sizeof text, "%Y-%m-%d %H:%M:%S", &local);
  return text;
}

// Starts `program` with `arguments` (argv[1...]) and `environment`, its standard output and
// error appended to `log_path` after the line `header`. Returns the child's pid. Throws
// std::runtime_error naming the log or the reason when it cannot start.
pid_t start_child(const std::string& program, const std::vector<std::string>& arguments,
                  const std::vector<std::string>& environment,
                  const std::filesystem::path& log_path, const std::string& header) {
  const int log = ::open(log_path.c_str(), O_WRONLY | O_CREAT | O_APPEND | O_CLOEXEC, 0644);
  if (log < 0)
    throw std::runtime_error(log_path.string() + ": cannot open: " + std::strerror(errno));
  const std::string header_line = header + "\n";
  if (::write(log, header_line.data(), header_line.size()) < 0) {
    const int error = errno;
    ::close(log);
    throw std::runtime_error(log_path.string() + ": cannot write: " + std::strerror(error));
  }
  // Everything the child needs, made before fork (the child only calls async-signal-safe code).
  std::vector<std::string> words{program};
  words.insert(words.end(), arguments.begin(), arguments.end());
  std::vector<std::string> variables = environment;
  std::vector<char*> argv = c_strings(words);
  std::vector<char*> envp = c_strings(variables);
  const std::string exec_failed = "nsr sweep: cannot run " + program + "\n";
  const pid_t sweep_pid = ::getpid();

  const pid_t pid = ::fork();
  if (pid == 0) {
    ::dup2(log, STDOUT_FILENO);
    ::dup2(log, STDERR_FILENO);
    ::signal(SIGINT, SIG_DFL);
    ::signal(SIGTERM, SIG_DFL);
    // When the sweep dies (even by SIGKILL) the run gets SIGINT: it checkpoints and stops
    // instead of running on unwatched, where a sweep started again would run it twice.
    ::prctl(PR_SET_PDEATHSIG, SIGINT);
    if (::getppid() != sweep_pid) ::_exit(kInterruptedExitCode);  // it died before the prctl
    ::execve(program.c_str(), argv.data(), envp.data());
    [[maybe_unused]] const ssize_t written =
        ::write(STDERR_FILENO, exec_failed.data(), exec_failed.size());
    ::_exit(127);
  }
  const int error = errno;
  ::close(log);
  if (pid < 0)
    throw std::runtime_error(std::string("cannot start a process: ") + std::strerror(error));
  return pid;
}

// ---------------------------------------------------------------------------------------------
// The sweep
// ---------------------------------------------------------------------------------------------

// A run going on in a child process.
struct RunningChild {
  pid_t pid = -1;
  const experiments::SweepPoint* point = nullptr;
  Clock::time_point start;
};

// How the runs of this process's share ended.
struct SweepCounts {
  int finished = 0;  // ran to their end now
  int skipped = 0;   // finished before
  int failed = 0;    // exited with an error or died
  int stopped = 0;   // stopped by Ctrl-C after a checkpoint
  std::vector<std::string> failed_folders;
};

// "1.2 s" or "3m05s".
std::string elapsed_text(Clock::time_point since) {
  const double seconds = std::chrono::duration<double>(Clock::now() - since).count();
  char text[32];
  if (seconds < 60.0) {
    std::snprintf(text, sizeof text, "%.1f s", seconds);
  } else {
    const long s = long(seconds + 0.5);
    std::snprintf(text, sizeof text, "%ldm%02lds", s / 60, s % 60);
  }
  return text;
}

// "a, b and c".
std::string listed(const std::vector<std::string>& items) {
  std::string text;
  for (std::size_t i = 0; i < items.size(); ++i)
    text += (i == 0 ? "" : i + 1 == items.size() ? " and " : ", ") + items[i];
  return text;
}

// "; its config.yaml differs from the sweep's in KEYS: it keeps its own" when the run folder's
// config is not the point's, else "".
std::string config_note(const experiments::SweepPoint& point) {
  try {
    experiments::ExperimentConfig own = experiments::RunFolder(point.folder).load_config();
    const std::vector<std::string> keys = experiments::differing_keys(own, point.config);
    if (keys.empty()) return "";
    return "; its config.yaml differs from the sweep's in " + listed(keys) + ": it keeps its own";
  } catch (const std::exception&) {
    return "";
  }
}

// ---------------------------------------------------------------------------------------------
// The sweep's runs, as child processes
// ---------------------------------------------------------------------------------------------

// The grid of a sweep's command line, checked whole before anything runs.
struct SweepPlan {
  std::string config_path;                      // CONFIG
  std::vector<experiments::SweepPoint> points;  // every run of the grid
  std::size_t seed_count = 0;                   // seeds per setting
};

// The plan of `args`; throws UsageError for a bad command line, grid or seed spec.
SweepPlan plan_from_arguments(const SweepArguments& args) {
  if (args.positional.empty())
    throw UsageError("a config file is needed (nsr sweep CONFIG --seeds SPEC)");
  SweepPlan plan;
  plan.config_path = args.positional.front();
  const std::vector<std::string> common_overrides(args.positional.begin() + 1,
                                                  args.positional.end());
  for (const std::string& text : common_overrides)
    if (text.find('=') == std::string::npos)
      throw UsageError("expected key=value overrides after CONFIG, got '" + text + "'");
  if (args.seeds.empty()) throw UsageError("--seeds is needed (e.g. --seeds 1-5)");
  if (args.jobs < 1)
    throw UsageError("--jobs: expected at least 1, got " + std::to_string(args.jobs));
  try {
    const std::vector<std::uint64_t> seeds = experiments::parse_seed_spec(args.seeds);
    plan.seed_count = seeds.size();
    std::vector<experiments::SweepSetting> settings;
    for (const std::string& text : args.settings)
      settings.push_back(experiments::parse_sweep_setting(text));
    plan.points = experiments::plan_sweep(plan.config_path, seeds, settings, common_overrides);
  } catch (const experiments::SweepError& e) {
    throw UsageError(e.what());
  }
  return plan;
}

// Runs this process's share of a plan, `jobs` at a time: skips the finished runs, prepares each
// other run's folder for its state (new, restart, stale, resume), starts it, reports its end,
// and on Ctrl-C passes SIGINT on to the running ones and waits for them.
class SweepScheduler {
 public:
  SweepScheduler(const SweepPlan& plan, std::vector<const experiments::SweepPoint*> mine,
                 std::string program, int jobs, std::string prefix, std::ostream& out)
      : plan_(plan),
        mine_(std::move(mine)),
        program_(std::move(program)),
        environment_(child_environment()),
        jobs_(jobs),
        prefix_(std::move(prefix)),
        out_(out) {}

  // Runs the share to its end (or to a stop); returns whether Ctrl-C stopped it.
  bool run();
  // How the runs ended, and how many were never started (after a stop).
  const SweepCounts& counts() const { return counts_; }
  std::size_t not_started() const { return mine_.size() - next_; }

  // One line of the sweep's output (with the MPI rank's prefix).
  void say(const std::string& line) const { out_ << prefix_ << line << '\n' << std::flush; }

 private:
  // "[3/12] ": the run's place in the whole grid.
  std::string tag(const experiments::SweepPoint& point) const {
    return "[" + std::to_string(point.index + 1) + "/" + std::to_string(plan_.points.size()) + "] ";
  }
  // Reports `point` as failed for `why`.
  void fail(const experiments::SweepPoint& point, const std::string& why);
  // Prepares the folder of `point` for `state` and starts its run (a failure is reported).
  void launch(const experiments::SweepPoint& point, experiments::RunState state);
  // Reports the end of `child` with wait status `status`.
  void report_end(const RunningChild& child, int status);
  // Starts runs while there are free slots (finished runs are skipped without one).
  void start_runs();
  // Reaps the runs that ended; returns whether any did.
  bool collect_ended_runs();

  const SweepPlan& plan_;                             // the whole grid
  std::vector<const experiments::SweepPoint*> mine_;  // this process's share, in order
  std::string program_;                               // the runs' nsr
  std::vector<std::string> environment_;              // the runs' environment
  const std::string& simulator_ = sim::default_simulator_fingerprint();  // this build's
  int jobs_;                                                             // runs at a time
  std::string prefix_;                 // "rank r: " of an MPI share, else ""
  std::ostream& out_;                  // the sweep's output
  SweepCounts counts_;                 // how the runs ended
  std::vector<RunningChild> running_;  // the runs going on
  std::size_t next_ = 0;               // the next run of mine_ to start
};

void SweepScheduler::fail(const experiments::SweepPoint& point, const std::string& why) {
  say(tag(point) + "failed    " + point.folder.string() + " (" + why + ")");
  ++counts_.failed;
  counts_.failed_folders.push_back(point.folder.string());
}

void SweepScheduler::launch(const experiments::SweepPoint& point, experiments::RunState state) {
  const experiments::RunFolder folder(point.folder);
  std::string verb = "started   ";
  std::string detail;
  try {
    if (state == experiments::RunState::kRestart) {
      experiments::clear_run_folder(folder, {kSweepLogName});
      verb = "restarted ";
      detail = " (it had no checkpoint: its old files were removed)";
    } else if (state == experiments::RunState::kStale) {
      const std::string recorded = folder.recorded_simulator();
      const std::filesystem::path aside = experiments::stale_folder_path(folder);
      std::filesystem::rename(folder.path(), aside);
      verb = "restarted ";
      detail =
          " (made with another simulator build, " + recorded + ": moved to " + aside.string() + ")";
    } else if (state == experiments::RunState::kResume) {
      verb = "resumed   ";
      detail = " (from its checkpoint" + config_note(point) + ")";
    }
    std::error_code error;
    std::filesystem::create_directories(folder.path(), error);
    if (error)
      throw std::runtime_error(folder.path().string() + ": cannot create: " + error.message());
    const std::vector<std::string> arguments =
        experiments::train_command_line(plan_.config_path, point, state);
    const std::string header = "=== " + now_text() + " nsr sweep (pid " +
                               std::to_string(::getpid()) + "): nsr " + shell_words(arguments);
    const pid_t pid =
        start_child(program_, arguments, environment_, folder.path() / kSweepLogName, header);
    running_.push_back(RunningChild{pid, &point, Clock::now()});
    say(tag(point) + verb + point.folder.string() + detail);
  } catch (const std::exception& e) {
    fail(point, e.what());
  }
}

void SweepScheduler::report_end(const RunningChild& child, int status) {
  const experiments::SweepPoint& point = *child.point;
  const std::string log = (point.folder / kSweepLogName).string();
  if (WIFEXITED(status) && WEXITSTATUS(status) == 0 &&
      experiments::RunFolder(point.folder).finished()) {
    say(tag(point) + "finished  " + point.folder.string() + " in " + elapsed_text(child.start));
    ++counts_.finished;
  } else if ((WIFEXITED(status) && WEXITSTATUS(status) == kInterruptedExitCode) ||
             (WIFSIGNALED(status) && WTERMSIG(status) == SIGINT)) {
    say(tag(point) + "stopped   " + point.folder.string() + " after " + elapsed_text(child.start) +
        " (run the sweep again to continue)");
    ++counts_.stopped;
  } else if (WIFEXITED(status)) {
    fail(point, WEXITSTATUS(status) == 0
                    ? "it exited without its finished marker; see " + log
                    : "exit code " + std::to_string(WEXITSTATUS(status)) + "; see " + log);
  } else {
    const int signal_number = WIFSIGNALED(status) ? WTERMSIG(status) : 0;
    fail(point, "killed by signal " + std::to_string(signal_number) + " (" +
                    (signal_number ? ::strsignal(signal_number) : "unknown") + "); see " + log);
  }
}

void SweepScheduler::start_runs() {
  while (next_ < mine_.size()) {
    const experiments::SweepPoint& point = *mine_[next_];
    const experiments::RunState state =
        experiments::run_state(experiments::RunFolder(point.folder), simulator_);
    if (state == experiments::RunState::kFinished) {
      say(tag(point) + "skipped   " + point.folder.string() + " (finished" + config_note(point) +
          ")");
      ++counts_.skipped;
      ++next_;
      continue;
    }
    if (running_.size() >= std::size_t(jobs_)) break;
    launch(point, state);
    ++next_;
  }
}

bool SweepScheduler::collect_ended_runs() {
  bool any_ended = false;
  for (std::size_t i = 0; i < running_.size();) {
    int status = 0;
    const pid_t ended = ::waitpid(running_[i].pid, &status, WNOHANG);
    if (ended == running_[i].pid || (ended < 0 && errno == ECHILD)) {
      if (ended < 0) status = 0xff00;  // lost (reaped elsewhere): reported as exit code 255
      report_end(running_[i], status);
      running_.erase(running_.begin() + std::ptrdiff_t(i));
      any_ended = true;
    } else {
      ++i;
    }
  }
  return any_ended;
}

bool SweepScheduler::run() {
  StopOnInterrupt stop_on_interrupt;
  bool stop_passed_on = false;
  while (true) {
    const bool stopping = StopOnInterrupt::requested().load();
    if (stopping && !stop_passed_on) {
      stop_passed_on = true;
      if (!running_.empty())
        say("nsr sweep: stopping: passing Ctrl-C on to " + std::to_string(running_.size()) +
            " run" + (running_.size() == 1 ? "" : "s") + ", waiting for their checkpoints");
      for (const RunningChild& child : running_) ::kill(child.pid, SIGINT);
    }
    if (!stopping) start_runs();
    if (running_.empty() && (stopping || next_ >= mine_.size())) break;
    if (!collect_ended_runs()) std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  return stop_passed_on;
}

}  // namespace

// ---------------------------------------------------------------------------------------------
// Command
// ---------------------------------------------------------------------------------------------

CLI::App* add_sweep_command(CLI::App& app, SweepArguments& args) {
  CLI::App* sweep = app.add_subcommand(
      "sweep",
      "Run a config over seeds and settings as parallel nsr train processes, skipping finished "
      "runs and resuming stopped ones (nsr sweep CONFIG --seeds 1-5 [--set KEY=V1,V2] [--jobs J] "
      "[key=value ...])");
  sweep->add_option("config_and_overrides", args.positional,
                    "CONFIG (a YAML file) then key=value overrides for every run");
  sweep->add_option("--seeds", args.seeds, "the seeds: a range 1-5, a list 0,2,7 or one seed 3");
  sweep
      ->add_option("--set", args.settings,
                   "KEY=V1,V2,...: run every value (repeatable; the grid is the product of all "
                   "--set options and the seeds)")
      ->allow_extra_args(false);
  sweep->add_option("--jobs,-j", args.jobs, "runs at a time (default 1)")
      ->check(CLI::Range(1, 1024));
  sweep->add_option("--program", args.program, "the nsr executable the runs use")->group("");
  return sweep;
}

void check_sweep_arguments(const SweepArguments& args) { plan_from_arguments(args); }

int run_sweep_command(const SweepArguments& args, std::ostream& out, std::ostream& err) {
  // The grid, all of it checked before anything runs.
  const SweepPlan plan = plan_from_arguments(args);
  const experiments::ProcessShare share = experiments::process_share_from_environment();
  const std::string program = args.program.empty() ? "/proc/self/exe" : args.program;
  if (::access(program.c_str(), X_OK) != 0)
    throw std::runtime_error("cannot run " + program + ": " + std::strerror(errno));

  // This process's share of the grid.
  std::vector<const experiments::SweepPoint*> mine;
  for (const experiments::SweepPoint& point : plan.points)
    if (experiments::is_in_share(point.index, share)) mine.push_back(&point);
  SweepScheduler scheduler(plan, mine, program, args.jobs,
                           share.size > 1 ? "rank " + std::to_string(share.rank) + ": " : "", out);
  {
    const std::size_t runs = plan.points.size();
    const std::size_t combinations = runs / plan.seed_count;
    std::string line = "nsr sweep: " + std::to_string(runs) + " run" + (runs == 1 ? "" : "s") +
                       " (" + std::to_string(plan.seed_count) + " seed" +
                       (plan.seed_count == 1 ? "" : "s") + " x " + std::to_string(combinations) +
                       " setting" + (combinations == 1 ? "" : "s") + ")";
    if (share.size > 1)
      line += ", " + std::to_string(mine.size()) + " of them on rank " +
              std::to_string(share.rank) + " of " + std::to_string(share.size);
    scheduler.say(line + ", " + std::to_string(args.jobs) + " at a time");
  }

  const Clock::time_point sweep_start = Clock::now();
  const bool interrupted = scheduler.run();

  // The summary.
  const SweepCounts& counts = scheduler.counts();
  std::string summary = "nsr sweep: " + std::to_string(mine.size()) + " run" +
                        (mine.size() == 1 ? "" : "s") + ": " + std::to_string(counts.finished) +
                        " finished, " + std::to_string(counts.skipped) + " skipped, " +
                        std::to_string(counts.failed) + " failed";
  if (counts.stopped > 0) summary += ", " + std::to_string(counts.stopped) + " stopped";
  if (scheduler.not_started() > 0)
    summary += ", " + std::to_string(scheduler.not_started()) + " not started";
  scheduler.say(summary + " in " + elapsed_text(sweep_start));
  if (counts.failed > 0)
    err << "nsr sweep: error: " << counts.failed << " run" << (counts.failed == 1 ? "" : "s")
        << " failed: " << listed(counts.failed_folders) << " (see sweep.log in "
        << (counts.failed == 1 ? "its folder" : "their folders") << ")\n"
        << std::flush;
  if (interrupted) return kInterruptedExitCode;
  return counts.failed > 0 || counts.stopped > 0 ? kFailureExitCode : 0;
}

}  // namespace nsr::cli
