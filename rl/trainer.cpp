#include "rl/trainer.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <istream>
#include <ostream>
#include <stdexcept>
#include <string>

#include "rl/parameter_io.h"

namespace nsr::rl {

namespace {

// Seconds since `start`.
double seconds_since(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

// Throws unless the settings describe a run that can be built.
void check_settings(const TrainerSettings& s) {
  auto positive = [](const char* name, long long value) {
    if (value < 1)
      throw std::invalid_argument(std::string("trainer settings: ") + name +
                                  " must be at least 1, got " + std::to_string(value));
  };
  positive("workers", s.workers);
  positive("rollouts_per_worker", s.rollouts_per_worker);
  positive("epochs", s.epochs);
  positive("cycles_per_epoch", s.cycles_per_epoch);
  positive("batch_size", s.batch_size);
  positive("threads", s.threads);
  if (s.updates_per_cycle < 0) positive("updates_per_cycle", s.updates_per_cycle);
  if (s.evaluation_episodes_per_worker < 0)
    positive("evaluation_episodes_per_worker", s.evaluation_episodes_per_worker);
}

// Stream ids of the environments' seeds per cycle: training and evaluation episodes.
constexpr std::uint64_t kTrainingStream = 1;
constexpr std::uint64_t kEvaluationStream = 2;
// The learner's initialisation stream (apart from every worker's).
constexpr std::uint64_t kLearnerStream = 0x4c6561726e6572ull;

}  // namespace

// ---------------------------------------------------------------------------------------------
// Construction
// ---------------------------------------------------------------------------------------------

Trainer::Trainer(const TrainerSettings& settings, const EnvFactory& factory, Reducer* reducer)
    : settings_((check_settings(settings), settings)),
      reducer_(reducer ? reducer : &local_reducer_),
      observation_normalizer_(1),
      goal_normalizer_(1),
      batch_(1, 1, 1, 1, 1) {
  if (settings_.threads > 1) threads_ = std::make_unique<ThreadPool>(settings_.threads);
  for (int k = 0; k < settings_.workers; ++k) {
    const int global_index = reducer_->rank() * settings_.workers + k;
    std::unique_ptr<GoalEnv> env = factory(global_index);
    if (!env) throw std::invalid_argument("trainer: the environment factory returned nothing");
    if (!workers_.empty() &&
        (env->spec().observation_size != workers_.front()->env().spec().observation_size ||
         env->spec().goal_size != workers_.front()->env().spec().goal_size ||
         env->spec().action_size != workers_.front()->env().spec().action_size))
      throw std::invalid_argument("trainer: the workers' environments differ in size");
    workers_.push_back(
        std::make_unique<TrainingWorker>(std::move(env), k, global_index, settings_));
  }
  const GoalEnvSpec& spec = workers_.front()->env().spec();
  observation_normalizer_ = Normalizer(spec.observation_size);
  goal_normalizer_ = Normalizer(spec.goal_size);
  Random learner_random(derived_seed(settings_.seed, kLearnerStream));
  learner_ = std::make_unique<DdpgLearner>(spec.observation_size, spec.goal_size, spec.action_size,
                                           Eigen::Index(settings_.workers) * settings_.batch_size,
                                           settings_.workers, learner_random, settings_.ddpg,
                                           threads_.get());
  batch_ = UpdateBatch(spec.observation_size, spec.goal_size, spec.action_size, settings_.workers,
                       settings_.batch_size);
  const int state_size = spec.observation_size + spec.goal_size;
  act_states_ = Matrix::Zero(state_size, settings_.workers);
  act_actions_ = Matrix::Zero(spec.action_size, settings_.workers);
  act_raw_observations_ = Matrix::Zero(spec.observation_size, settings_.workers);
  act_raw_goals_ = Matrix::Zero(spec.goal_size, settings_.workers);
  worker_actions_.assign(settings_.workers, Eigen::VectorXd::Zero(spec.action_size));
  episode_successes_.assign(settings_.workers, 0);
  rnd_losses_.assign(settings_.workers, 0.0f);
  normalizer_statistics_[0] = observation_normalizer_.local();
  normalizer_statistics_[1] = goal_normalizer_.local();
}

Trainer::~Trainer() = default;

// ---------------------------------------------------------------------------------------------
// Episodes
// ---------------------------------------------------------------------------------------------

void Trainer::normalize_current_observations() {
  const int observation_size = observation_normalizer_.size();
  for (int k = 0; k < worker_count(); ++k) {
    act_raw_observations_.col(k) = workers_[k]->observation().observation.cast<float>();
    act_raw_goals_.col(k) = workers_[k]->observation().desired_goal.cast<float>();
  }
  observation_normalizer_.normalize(act_raw_observations_, act_states_.topRows(observation_size));
  goal_normalizer_.normalize(act_raw_goals_, act_states_.bottomRows(goal_normalizer_.size()));
}

int Trainer::run_episodes(bool explore, int episodes_per_worker, std::uint64_t stream) {
  const int steps = workers_.front()->env().spec().max_episode_steps;
  const int thread_count = threads_ ? threads_->size() : 1;
  std::vector<int>& successes = episode_successes_;
  std::fill(successes.begin(), successes.end(), 0);
  // Workers k = i, i + T, ... on thread i; each uses only its own env and stream.
  auto for_each_worker = [&](auto&& body) {
    auto share = [&](int i) {
      for (int k = i; k < worker_count(); k += thread_count) body(k);
    };
    if (threads_)
      threads_->run(share);
    else
      share(0);
  };
  for (int e = 0; e < episodes_per_worker; ++e) {
    // The first episode of the cycle reseeds each env from (seed, worker, cycle), so a run
    // resumed at any cycle continues exactly.
    for_each_worker([&](int k) {
      std::optional<std::uint64_t> seed;
      if (e == 0)
        seed = derived_seed(settings_.seed + std::uint64_t(workers_[k]->global_index()),
                            std::uint64_t(cycles_done_), stream);
      workers_[k]->begin_episode(settings_, seed);
    });
    for (int t = 0; t < steps; ++t) {
      normalize_current_observations();
      check_finite_columns(act_raw_observations_, "observation", t, !explore);
      check_finite_columns(act_raw_goals_, "desired goal", t, !explore);
      learner_->act(act_states_, act_actions_);
      check_finite_columns(act_actions_, "action", t, !explore);
      for_each_worker([&](int k) {
        Eigen::VectorXd& action = worker_actions_[k];
        action = act_actions_.col(k).cast<double>();
        if (explore) workers_[k]->explore(action, settings_);
        const StepResult& result = workers_[k]->step_episode(t, action);
        if (t + 1 == steps && result.is_success > 0.5) ++successes[k];
      });
    }
    if (explore)
      for (auto& worker : workers_) worker->store_episode();
  }
  int total = 0;
  for (int s : successes) total += s;
  return total;
}

// ---------------------------------------------------------------------------------------------
// The non-finite guard
// ---------------------------------------------------------------------------------------------

std::string Trainer::where(bool evaluation) const {
  // run_cycle evaluates after counting the cycle.
  const std::int64_t per_epoch = settings_.cycles_per_epoch;
  const std::int64_t cycle = std::max<std::int64_t>(0, cycles_done_ - (evaluation ? 1 : 0));
  return "epoch " + std::to_string(cycle / per_epoch) + ", cycle " +
         std::to_string(cycle % per_epoch) + (evaluation ? " (evaluation)" : "");
}

void Trainer::check_finite_columns(const Matrix& values, const char* what, int step,
                                   bool evaluation) const {
  if (values.allFinite()) return;
  for (int k = 0; k < int(values.cols()); ++k)
    if (!values.col(k).allFinite())
      throw NonFiniteError(where(evaluation) + ", step " + std::to_string(step) + ": " + what +
                           " of worker " + std::to_string(workers_[k]->global_index()) +
                           " is not finite");
}

void Trainer::check_finite_losses(const UpdateReport& update, int u) const {
  const std::pair<const char*, double> losses[] = {{"critic loss", update.losses.critic},
                                                   {"actor loss", update.losses.actor},
                                                   {"RND loss", update.rnd_loss}};
  for (const auto& [name, value] : losses)
    if (!std::isfinite(value))
      throw NonFiniteError(where(false) + ", update " + std::to_string(u) + ": " + name + " is " +
                           std::to_string(value));
}

void Trainer::check_finite_parameters() const {
  const std::pair<const char*, const Mlp*> networks[] = {
      {"actor", &learner_->actor()},
      {"critic", &learner_->critic()},
      {"target actor", &learner_->target_actor()},
      {"target critic", &learner_->target_critic()}};
  for (const auto& [name, network] : networks)
    if (!network->parameters().allFinite())
      throw NonFiniteError(where(false) + ": " + name + " parameters are not finite");
}

double Trainer::evaluate() {
  const auto start = std::chrono::steady_clock::now();
  const int episodes = settings_.evaluation_episodes_per_worker;
  double counts[2] = {double(run_episodes(false, episodes, kEvaluationStream)),
                      double(episodes * worker_count())};
  reducer_->sum(counts, 2);
  time_env_s_ += seconds_since(start);
  return counts[1] > 0 ? counts[0] / counts[1] : 0.0;
}

void Trainer::act(const GoalObservation& observation, Eigen::Ref<Eigen::VectorXd> action) {
  const int observation_size = observation_normalizer_.size();
  // Column 0 of the rollout buffers (act is not called during a rollout).
  act_raw_observations_.col(0) = observation.observation.cast<float>();
  act_raw_goals_.col(0) = observation.desired_goal.cast<float>();
  observation_normalizer_.normalize(act_raw_observations_.leftCols(1),
                                    act_states_.topRows(observation_size).leftCols(1));
  goal_normalizer_.normalize(act_raw_goals_.leftCols(1),
                             act_states_.bottomRows(goal_normalizer_.size()).leftCols(1));
  learner_->act(act_states_.leftCols(1), act_actions_.leftCols(1));
  action = act_actions_.col(0).cast<double>();
}

// ---------------------------------------------------------------------------------------------
// Normalisers and updates
// ---------------------------------------------------------------------------------------------

void Trainer::update_normalizers() {
  // Every worker adds HER samples of its new episodes to the shared local sums; the sums over
  // all workers of the run divided by their number are the reference's MPI average.
  for (auto& worker : workers_)
    worker->accumulate_normalizer_samples(settings_.rollouts_per_worker, observation_normalizer_,
                                          goal_normalizer_);
  for (int i = 0; i < 2; ++i) {
    Normalizer* normalizer = i == 0 ? &observation_normalizer_ : &goal_normalizer_;
    Normalizer::LocalStatistics& stats = normalizer_statistics_[i];
    stats.sum = normalizer->local().sum;
    stats.sumsq = normalizer->local().sumsq;
    stats.count = normalizer->local().count;
    reducer_->sum(stats.sum.data(), long(stats.sum.size()));
    reducer_->sum(stats.sumsq.data(), long(stats.sumsq.size()));
    reducer_->sum(&stats.count, 1);
    const double workers = double(total_workers());
    stats.sum /= workers;
    stats.sumsq /= workers;
    stats.count /= workers;
    normalizer->add_to_totals(stats);
    normalizer->clear_local();
  }
}

CycleReport Trainer::run_cycle() {
  if (finished()) throw std::logic_error("Trainer::run_cycle: the run has finished");
  const auto cycle_start = std::chrono::steady_clock::now();
  CycleReport report;
  report.epoch = int(cycles_done_ / settings_.cycles_per_epoch);
  report.cycle = int(cycles_done_ % settings_.cycles_per_epoch);
  report.end_of_epoch = report.cycle + 1 == settings_.cycles_per_epoch;

  // Rollouts with exploration, stored in each worker's buffer.
  const auto env_start = std::chrono::steady_clock::now();
  run_episodes(true, settings_.rollouts_per_worker, kTrainingStream);
  const int steps = workers_.front()->env().spec().max_episode_steps;
  episodes_ += std::int64_t(settings_.rollouts_per_worker) * worker_count();
  env_steps_ += std::int64_t(settings_.rollouts_per_worker) * worker_count() * steps;
  time_env_s_ += seconds_since(env_start);

  // Normalisers, then the updates and the soft target update.
  const auto update_start = std::chrono::steady_clock::now();
  update_normalizers();
  double rnd_loss_sum = 0.0, weight_sum = 0.0, weight_max = 0.0;
  for (int u = 0; u < settings_.updates_per_cycle; ++u) {
    const UpdateReport update = run_update();
    check_finite_losses(update, u);
    report.actor_loss += update.losses.actor;
    report.critic_loss += update.losses.critic;
    rnd_loss_sum += update.rnd_loss;
    weight_sum += update.weight_mean;
    weight_max = std::max(weight_max, update.weight_max);
  }
  learner_->update_targets();
  check_finite_parameters();
  time_update_s_ += seconds_since(update_start);
  ++cycles_done_;

  const int updates = std::max(1, settings_.updates_per_cycle);
  report.actor_loss /= updates;
  report.critic_loss /= updates;
  report.rnd_loss = rnd_loss_sum / updates;
  report.weight_mean = weight_sum / updates;
  report.weight_max = weight_max;

  // Evaluation: after every epoch, and after every cycle of the first epochs if asked.
  if (report.end_of_epoch || report.epoch < settings_.evaluate_every_cycle_epochs) {
    report.evaluated = true;
    report.success_rate = evaluate();
  }
  time_total_s_ += seconds_since(cycle_start);
  const std::int64_t processes = reducer_->size();
  report.env_steps = env_steps_ * processes;
  report.episodes = episodes_ * processes;
  report.updates = updates_;
  report.time_total_s = time_total_s_;
  report.time_env_s = time_env_s_;
  report.time_update_s = time_update_s_;
  return report;
}

UpdateReport Trainer::run_update() {
  const int thread_count = threads_ ? threads_->size() : 1;
  // Each worker samples, normalises, computes its novelty and weights (threads split them).
  auto prepare = [&](int i) {
    for (int k = i; k < worker_count(); k += thread_count)
      workers_[k]->prepare_batch(observation_normalizer_, goal_normalizer_, batch_);
  };
  if (threads_)
    threads_->run(prepare);
  else
    prepare(0);
  UpdateReport report;
  const int passes = workers_.front()->weighting().passes();
  for (int pass = 0; pass < passes; ++pass) {
    if (pass > 0)
      for (auto& worker : workers_) worker->write_pass_weights(pass, batch_);
    report.losses = learner_->update(batch_, *reducer_);  // the reference reports the last pass
    ++updates_;
  }
  // Each worker's RND step on its batch.
  auto train_rnd = [&](int i) {
    for (int k = i; k < worker_count(); k += thread_count)
      rnd_losses_[k] = workers_[k]->train_rnd();
  };
  if (threads_)
    threads_->run(train_rnd);
  else
    train_rnd(0);
  for (int k = 0; k < worker_count(); ++k) {
    report.rnd_loss += rnd_losses_[k] / double(worker_count());
    report.weight_mean += workers_[k]->weighting().mean() / double(worker_count());
    report.weight_max = std::max(report.weight_max, double(workers_[k]->weighting().max()));
  }
  return report;
}

bool Trainer::finished() const {
  return cycles_done_ >= std::int64_t(settings_.epochs) * settings_.cycles_per_epoch;
}

void Trainer::train(const std::function<bool(const CycleReport&)>& on_cycle) {
  while (!finished()) {
    const CycleReport report = run_cycle();
    if (on_cycle && !on_cycle(report)) return;
  }
}

// ---------------------------------------------------------------------------------------------
// Checkpoint state
// ---------------------------------------------------------------------------------------------

namespace {

// Writes and reads one fixed-size value.
template <typename T>
void write_value(std::ostream& out, const T& value) {
  out.write(reinterpret_cast<const char*>(&value), sizeof value);
}
template <typename T>
T read_value(std::istream& in, const char* what) {
  T value{};
  in.read(reinterpret_cast<char*>(&value), sizeof value);
  if (!in) throw std::runtime_error(std::string(what) + ": stream ends early");
  return value;
}

// Writes and reads a string with its length.
void write_string(std::ostream& out, const std::string& text) {
  write_value<std::uint64_t>(out, text.size());
  out.write(text.data(), std::streamsize(text.size()));
}
std::string read_string(std::istream& in, const char* what) {
  const auto size = read_value<std::uint64_t>(in, what);
  if (size > (1u << 20)) throw std::runtime_error(std::string(what) + ": implausible length");
  std::string text(size, '\0');
  in.read(text.data(), std::streamsize(size));
  if (!in) throw std::runtime_error(std::string(what) + ": stream ends early");
  return text;
}

}  // namespace

void Trainer::save(std::ostream& out, bool with_buffers) const {
  write_value<std::int32_t>(out, worker_count());
  write_value<std::int64_t>(out, cycles_done_);
  write_value<std::int64_t>(out, env_steps_);
  write_value<std::int64_t>(out, episodes_);
  write_value<std::int64_t>(out, updates_);
  write_value<double>(out, time_total_s_);
  write_value<double>(out, time_env_s_);
  write_value<double>(out, time_update_s_);
  learner_->save(out);
  observation_normalizer_.save(out);
  goal_normalizer_.save(out);
  write_value<std::uint8_t>(out, with_buffers ? 1 : 0);
  for (const auto& worker : workers_) {
    write_string(out, worker->random().save());
    worker->rnd().save(out);
    if (with_buffers) worker->buffer().save(out);
  }
}

void Trainer::load(std::istream& in) {
  const auto workers = read_value<std::int32_t>(in, "trainer state");
  if (workers != worker_count())
    throw std::runtime_error("trainer state: written with " + std::to_string(workers) +
                             " workers, this run has " + std::to_string(worker_count()));
  cycles_done_ = read_value<std::int64_t>(in, "trainer state");
  env_steps_ = read_value<std::int64_t>(in, "trainer state");
  episodes_ = read_value<std::int64_t>(in, "trainer state");
  updates_ = read_value<std::int64_t>(in, "trainer state");
  time_total_s_ = read_value<double>(in, "trainer state");
  time_env_s_ = read_value<double>(in, "trainer state");
  time_update_s_ = read_value<double>(in, "trainer state");
  learner_->load(in);
  observation_normalizer_.load(in);
  goal_normalizer_.load(in);
  const bool with_buffers = read_value<std::uint8_t>(in, "trainer state") != 0;
  for (auto& worker : workers_) {
    worker->random().restore(read_string(in, "worker random state"));
    worker->rnd().load(in);
    if (with_buffers) {
      worker->buffer().load(in);
    } else {
      worker->buffer().clear();
    }
  }
}

}  // namespace nsr::rl
