// Tests of rl/ddpg_learner, the heart of the learner. A small learner (obs 5, goal 3, act 4, two
// hidden layers of 16) updates on a batch of 2 workers x 6 samples, and its actor and critic
// gradients are compared with central finite differences of the losses of the NSR reference's
// agent.py, evaluated in double by an independent forward pass of the four networks written here
// from the parameters captured before the update:
//   y   = clamp(r + γ Q_targ(x', π_targ(x')), -1/(1-γ), 0)                      (constant)
//   L_Q = Σ_k mean_{i∈k} (wc_i (y_i - Q(x_i, a_i)))²
//   L_π = Σ_k [ -mean_{i∈k} wa_i Q(x_i, π(x_i)) + action_l2 mean_{i∈k, j} π_ij² ]  (critic fixed)
// Also: the weights as constants (scaling laws), the reported losses, the per-worker sum, thread
// counts and determinism, the Adam steps, the soft target update, act(), the parameter counts of
// the reference's networks and the errors.

#include "rl/ddpg_learner.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <functional>
#include <memory>
#include <stdexcept>
#include <utility>
#include <vector>

#include "rl/mlp.h"
#include "rl/mlp_workspace.h"
#include "rl/random.h"
#include "rl/reducer.h"
#include "rl/tensor.h"
#include "rl/thread_pool.h"
#include "rl/update_batch.h"
#include "tests/rl/gradient_check.h"

namespace nsr::rl {
namespace {

using test_support::activate;
using test_support::finite_differences;
using test_support::relative_error;

using Eigen::MatrixXd;
using Eigen::VectorXd;

constexpr int kObs = 5, kGoal = 3, kAct = 4, kState = kObs + kGoal;
constexpr int kWorkers = 2, kPerWorker = 6, kColumns = kWorkers * kPerWorker;
constexpr std::uint64_t kSeed = 2024;

// ---------------------------------------------------------------------------------------------
// Helpers: data, the double-precision reference, finite differences, comparisons
// ---------------------------------------------------------------------------------------------

// The small learner's settings: two hidden layers of 16.
DdpgSettings small_settings() {
  DdpgSettings settings;
  settings.hidden_size = 16;
  settings.hidden_layers = 2;
  return settings;
}

// A learner from `seed` for batches of up to kColumns columns.
std::unique_ptr<DdpgLearner> make_learner(DdpgSettings settings = small_settings(),
                                          ThreadPool* threads = nullptr,
                                          std::uint64_t seed = kSeed) {
  Random random(seed);
  return std::make_unique<DdpgLearner>(kObs, kGoal, kAct, kColumns, 8, random, settings, threads);
}

// Uniform draws in [low, high) into a matrix or vector.
template <typename Derived>
void fill_uniform(Eigen::MatrixBase<Derived>& m, Random& random, double low, double high) {
  for (Eigen::Index j = 0; j < m.cols(); ++j)
    for (Eigen::Index i = 0; i < m.rows(); ++i) m(i, j) = float(random.uniform(low, high));
}

// Random normalised states and next states and actions in [-1, 1], rewards in {-1, 0}; weights
// all 1, or (distinct) critic weights in [1, 3] and actor weights in [0.5, 2].
UpdateBatch make_batch(bool distinct_weights, std::uint64_t seed = 77) {
  UpdateBatch batch(kObs, kGoal, kAct, kWorkers, kPerWorker);
  Random random(seed);
  fill_uniform(batch.states, random, -1.0, 1.0);
  fill_uniform(batch.next_states, random, -1.0, 1.0);
  fill_uniform(batch.actions, random, -1.0, 1.0);
  for (Eigen::Index i = 0; i < batch.columns(); ++i)
    batch.rewards[i] = random.uniform() < 0.5 ? -1.0f : 0.0f;
  if (distinct_weights) {
    fill_uniform(batch.critic_weights, random, 1.0, 3.0);
    fill_uniform(batch.actor_weights, random, 0.5, 2.0);
  }
  return batch;
}

// An MLP in double from its own description: input -> hidden x hidden_layers -> output, relu
// hidden layers, each layer's W (out x in, column-major) then b.
struct DoubleMlp {
  int input, hidden, hidden_layers, output;
  Activation output_activation;

  Eigen::Index parameter_count() const {
    Eigen::Index count = 0;
    int in = input;
    for (int l = 0; l <= hidden_layers; ++l) {
      const int out = l == hidden_layers ? output : hidden;
      count += Eigen::Index(out) * in + out;
      in = out;
    }
    return count;
  }
  MatrixXd forward(const VectorXd& p, const MatrixXd& x) const {
    MatrixXd a = x;
    Eigen::Index offset = 0;
    int in = input;
    for (int l = 0; l <= hidden_layers; ++l) {
      const bool last = l == hidden_layers;
      const int out = last ? output : hidden;
      const Eigen::Map<const MatrixXd> w(p.data() + offset, out, in);
      const Eigen::Map<const VectorXd> b(p.data() + offset + Eigen::Index(out) * in, out);
      MatrixXd z = w * a;
      z.colwise() += b;
      a = activate(last ? output_activation : Activation::kRelu, z);
      offset += Eigen::Index(out) * in + out;
      in = out;
    }
    return a;
  }
};

// [top; bottom].
MatrixXd stack(const MatrixXd& top, const MatrixXd& bottom) {
  MatrixXd m(top.rows() + bottom.rows(), top.cols());
  m << top, bottom;
  return m;
}

// The learner's four networks and settings captured (before an update) in double, with the
// losses of the reference's agent.py as functions of the actor's and the critic's parameters.
struct Reference {
  Reference(const DdpgLearner& learner, const UpdateBatch& batch)
      : settings(learner.settings()),
        actor_shape{kState, settings.hidden_size, settings.hidden_layers, kAct, Activation::kTanh},
        critic_shape{kState + kAct, settings.hidden_size, settings.hidden_layers, 1,
                     Activation::kIdentity},
        actor(learner.actor().parameters().cast<double>()),
        critic(learner.critic().parameters().cast<double>()),
        target_actor(learner.target_actor().parameters().cast<double>()),
        target_critic(learner.target_critic().parameters().cast<double>()),
        workers(batch.workers),
        per_worker(batch.batch_per_worker),
        x(batch.states.cast<double>()),
        x_next(batch.next_states.cast<double>()),
        a(batch.actions.cast<double>()),
        r(batch.rewards.cast<double>()),
        wc(batch.critic_weights.cast<double>()),
        wa(batch.actor_weights.cast<double>()) {
    EXPECT_EQ(actor_shape.parameter_count(), actor.size());
    EXPECT_EQ(critic_shape.parameter_count(), critic.size());
    // y, held constant.
    const double gamma = settings.gamma;
    const MatrixXd q_next = critic_shape.forward(
        target_critic, stack(x_next, actor_shape.forward(target_actor, x_next)));
    y = (r + gamma * q_next.row(0).transpose()).cwiseMax(-1.0 / (1.0 - gamma)).cwiseMin(0.0);
  }

  // L_Q as a function of the critic's parameters.
  double critic_loss(const VectorXd& critic_parameters) const {
    const VectorXd q = critic_shape.forward(critic_parameters, stack(x, a)).row(0).transpose();
    const VectorXd td = wc.cwiseProduct(y - q);
    double loss = 0.0;
    for (int k = 0; k < workers; ++k)
      loss += td.segment(k * per_worker, per_worker).squaredNorm() / per_worker;
    return loss;
  }
  // L_π as a function of the actor's parameters (the critic at its captured parameters).
  double actor_loss(const VectorXd& actor_parameters) const {
    const MatrixXd pi = actor_shape.forward(actor_parameters, x);
    const VectorXd q = critic_shape.forward(critic, stack(x, pi)).row(0).transpose();
    double loss = 0.0;
    for (int k = 0; k < workers; ++k) {
      loss -= wa.segment(k * per_worker, per_worker).dot(q.segment(k * per_worker, per_worker)) /
              per_worker;
      loss += settings.action_l2 * pi.middleCols(k * per_worker, per_worker).squaredNorm() /
              double(per_worker * kAct);
    }
    return loss;
  }

  DdpgSettings settings;
  DoubleMlp actor_shape, critic_shape;
  VectorXd actor, critic, target_actor, target_critic;
  int workers, per_worker;
  MatrixXd x, x_next, a;
  VectorXd r, wc, wa, y;
};

// Whether `actual` is one of the float roundings of tau * online + (1 - tau) * target that a
// compiler may produce (separately rounded products, or either product fused into the sum).
bool is_soft_update(float actual, float online, float target, float tau) {
  volatile float a = tau * online;
  volatile float b = (1.0f - tau) * target;
  const float unfused = a + b;
  return actual == unfused || actual == std::fma(tau, online, b) ||
         actual == std::fma(1.0f - tau, target, a);
}

// The gradients and losses of one update of a fresh learner.
struct UpdateResult {
  Vector actor_gradients, critic_gradients;
  UpdateLosses losses;
};
UpdateResult update_once(const UpdateBatch& batch, DdpgSettings settings = small_settings(),
                         ThreadPool* threads = nullptr) {
  auto learner = make_learner(settings, threads);
  LocalReducer reducer;
  UpdateResult result;
  result.losses = learner->update(batch, reducer);
  result.actor_gradients = learner->actor_gradients();
  result.critic_gradients = learner->critic_gradients();
  return result;
}

// max |a - b| relative to max |b|.
double scaled_difference(const Vector& a, const Vector& b) {
  return double((a - b).cwiseAbs().maxCoeff()) / std::max(double(b.cwiseAbs().maxCoeff()), 1e-30);
}

// ---------------------------------------------------------------------------------------------
// Gradients against double finite differences
// ---------------------------------------------------------------------------------------------

// Runs one update and checks both gradients and both losses against the reference; returns the
// measured errors (actor, critic).
std::pair<double, double> check_update_against_reference(DdpgLearner& learner,
                                                         const UpdateBatch& batch,
                                                         const char* label) {
  const Reference reference(learner, batch);  // parameters before the update
  LocalReducer reducer;
  const UpdateLosses losses = learner.update(batch, reducer);

  const VectorXd numeric_actor = finite_differences(
      [&](const VectorXd& p) { return reference.actor_loss(p); }, reference.actor);
  const VectorXd numeric_critic = finite_differences(
      [&](const VectorXd& p) { return reference.critic_loss(p); }, reference.critic);
  const double error_actor =
      relative_error(learner.actor_gradients().cast<double>(), numeric_actor);
  const double error_critic =
      relative_error(learner.critic_gradients().cast<double>(), numeric_critic);
  std::printf("[ measured ] %s: max relative gradient error actor %.2e, critic %.2e\n", label,
              error_actor, error_critic);
  EXPECT_LT(error_actor, 1e-4);
  EXPECT_LT(error_critic, 1e-4);
  EXPECT_GT(numeric_actor.cwiseAbs().maxCoeff(), 1e-3);  // not a trivially zero gradient
  EXPECT_GT(numeric_critic.cwiseAbs().maxCoeff(), 1e-3);

  // Reported losses: the summed losses divided by the number of workers.
  const double actor_loss = reference.actor_loss(reference.actor) / kWorkers;
  const double critic_loss = reference.critic_loss(reference.critic) / kWorkers;
  EXPECT_NEAR(losses.actor, actor_loss, 1e-5 * std::abs(actor_loss));
  EXPECT_NEAR(losses.critic, critic_loss, 1e-5 * std::abs(critic_loss));
  return {error_actor, error_critic};
}

// (a) all weights 1.
TEST(DdpgLearnerTest, GradientsMatchDoubleFiniteDifferencesUnitWeights) {
  auto learner = make_learner();
  const UpdateBatch batch = make_batch(false);
  check_update_against_reference(*learner, batch, "unit weights");
}

// (b) distinct positive critic and actor weights (the critic weight inside the square).
TEST(DdpgLearnerTest, GradientsMatchDoubleFiniteDifferencesDistinctWeights) {
  auto learner = make_learner();
  const UpdateBatch batch = make_batch(true);
  ASSERT_NE(batch.critic_weights, batch.actor_weights);
  check_update_against_reference(*learner, batch, "distinct weights");
}

// (c) other settings: action_l2 0.5, gamma 0.9, three hidden layers of 12, and a second update
// from the parameters and Adam state of the first (the gradients are always those of the
// parameters the update starts from).
TEST(DdpgLearnerTest, GradientsMatchDoubleFiniteDifferencesOtherSettingsAndSecondUpdate) {
  DdpgSettings settings;
  settings.hidden_size = 12;
  settings.hidden_layers = 3;
  settings.gamma = 0.9f;
  settings.action_l2 = 0.5f;
  auto learner = make_learner(settings);
  const UpdateBatch batch = make_batch(true, 5);
  check_update_against_reference(*learner, batch, "l2 0.5, gamma 0.9, 3x12, first update");
  learner->update_targets();
  const UpdateBatch second = make_batch(true, 6);
  check_update_against_reference(*learner, second, "l2 0.5, gamma 0.9, 3x12, second update");
}

// The target clip: with the target critic's output bias moved to -100 every target is clipped to
// -1/(1-γ) = -50, and with +100 to 0; the gradients still match (y constant either way).
TEST(DdpgLearnerTest, GradientsMatchWithClippedTargets) {
  for (const float target_bias : {-100.0f, 100.0f}) {
    SCOPED_TRACE(target_bias);
    auto learner = make_learner();
    // Move only the target critic's output bias: a soft update from an online critic whose
    // output bias is set so that 0.05 b + 0.95 b_target = target_bias, then restore the critic.
    const Vector critic = learner->critic().parameters();
    const Eigen::Index bias = critic.size() - 1;
    const float b_target = learner->target_critic().parameters()[bias];
    learner->critic().parameters()[bias] = (target_bias - 0.95f * b_target) / 0.05f;
    learner->update_targets();
    learner->critic().parameters() = critic;
    ASSERT_NEAR(learner->target_critic().parameters()[bias], target_bias, 1e-2);

    const UpdateBatch batch = make_batch(true, 8);
    const Reference reference(*learner, batch);
    const double clipped = target_bias < 0 ? -1.0 / (1.0 - double(learner->settings().gamma)) : 0.0;
    for (Eigen::Index i = 0; i < reference.y.size(); ++i) EXPECT_DOUBLE_EQ(reference.y[i], clipped);
    check_update_against_reference(
        *learner, batch, target_bias < 0 ? "targets clipped to -50" : "targets clipped to 0");
  }
}

// ---------------------------------------------------------------------------------------------
// The weights as constants, the per-worker sums
// ---------------------------------------------------------------------------------------------

// The weights are constants that scale the terms: critic weights x2 scale the critic gradient
// and loss by 4 (the weight sits inside the square) and leave the actor untouched; actor weights
// x2 double only the Q part of the actor gradient (G(2 wa) - G(wa) is the gradient with
// action_l2 = 0, and 2 G(wa) - G(2 wa) the gradient with wa = 0, the L2 part) and leave the critic
// untouched.
TEST(DdpgLearnerTest, WeightScalingLaws) {
  const UpdateBatch batch = make_batch(true);
  const UpdateResult base = update_once(batch);

  UpdateBatch critic_doubled = batch;
  critic_doubled.critic_weights *= 2.0f;
  const UpdateResult c2 = update_once(critic_doubled);
  EXPECT_LT(scaled_difference(c2.critic_gradients, 4.0f * base.critic_gradients), 1e-6);
  EXPECT_NEAR(c2.losses.critic, 4.0 * base.losses.critic, 1e-6 * base.losses.critic);
  EXPECT_EQ(c2.actor_gradients, base.actor_gradients);
  EXPECT_EQ(c2.losses.actor, base.losses.actor);

  UpdateBatch actor_doubled = batch;
  actor_doubled.actor_weights *= 2.0f;
  const UpdateResult a2 = update_once(actor_doubled);
  EXPECT_EQ(a2.critic_gradients, base.critic_gradients);
  EXPECT_EQ(a2.losses.critic, base.losses.critic);

  DdpgSettings no_l2 = small_settings();
  no_l2.action_l2 = 0.0f;
  const UpdateResult q_part = update_once(batch, no_l2);
  UpdateBatch no_actor_weights = batch;
  no_actor_weights.actor_weights.setZero();
  const UpdateResult l2_part = update_once(no_actor_weights);
  // The parts add up to the whole, and doubling wa doubles the Q part only.
  EXPECT_LT(
      scaled_difference(base.actor_gradients, q_part.actor_gradients + l2_part.actor_gradients),
      1e-5);
  EXPECT_LT(scaled_difference(a2.actor_gradients - base.actor_gradients, q_part.actor_gradients),
            1e-4);
  EXPECT_LT(
      scaled_difference(2.0f * base.actor_gradients - a2.actor_gradients, l2_part.actor_gradients),
      1e-4);
  EXPECT_NEAR(a2.losses.actor, 2.0 * q_part.losses.actor + l2_part.losses.actor,
              1e-5 * std::abs(a2.losses.actor));
  // Both parts are substantial (the test would be vacuous otherwise).
  EXPECT_GT(q_part.actor_gradients.norm(), 0.1f * base.actor_gradients.norm());
  EXPECT_GT(l2_part.actor_gradients.norm(), 0.1f * base.actor_gradients.norm());
}

// Each worker's losses are means over its own B samples and the workers' gradients are summed:
// the same 12 transitions as 1 worker of 12 give exactly half the gradients of 2 workers of 6,
// and the same reported losses (the mean of the workers' losses).
TEST(DdpgLearnerTest, WorkerMeansAreSummed) {
  const UpdateBatch two = make_batch(true);
  UpdateBatch one(kObs, kGoal, kAct, 1, kColumns);
  one.states = two.states;
  one.next_states = two.next_states;
  one.actions = two.actions;
  one.rewards = two.rewards;
  one.critic_weights = two.critic_weights;
  one.actor_weights = two.actor_weights;
  const UpdateResult by_two = update_once(two), by_one = update_once(one);
  EXPECT_LT(scaled_difference(2.0f * by_one.actor_gradients, by_two.actor_gradients), 1e-6);
  EXPECT_LT(scaled_difference(2.0f * by_one.critic_gradients, by_two.critic_gradients), 1e-6);
  EXPECT_NEAR(by_one.losses.actor, by_two.losses.actor, 1e-6 * std::abs(by_two.losses.actor));
  EXPECT_NEAR(by_one.losses.critic, by_two.losses.critic, 1e-6 * by_two.losses.critic);
}

// ---------------------------------------------------------------------------------------------
// Threads and determinism
// ---------------------------------------------------------------------------------------------

// Splitting the columns over 2 threads (at the worker boundary), 3 threads (4 columns each,
// across it) or 5 threads (3, 3, 3, 3 and an empty share) gives the 1-thread gradients and
// losses to float round-off.
TEST(DdpgLearnerTest, ThreadCountDoesNotChangeResults) {
  const UpdateBatch batch = make_batch(true);
  const UpdateResult single = update_once(batch);
  for (int threads : {2, 3, 5}) {
    SCOPED_TRACE(threads);
    ThreadPool pool(threads);
    const UpdateResult split = update_once(batch, small_settings(), &pool);
    const double error_actor =
        relative_error(split.actor_gradients.cast<double>(), single.actor_gradients.cast<double>());
    const double error_critic = relative_error(split.critic_gradients.cast<double>(),
                                               single.critic_gradients.cast<double>());
    std::printf("[ measured ] %d threads vs 1: max relative difference actor %.2e, critic %.2e\n",
                threads, error_actor, error_critic);
    EXPECT_LT(error_actor, 1e-5);
    EXPECT_LT(error_critic, 1e-5);
    EXPECT_NEAR(split.losses.actor, single.losses.actor, 1e-6 * std::abs(single.losses.actor));
    EXPECT_NEAR(split.losses.critic, single.losses.critic, 1e-6 * single.losses.critic);
  }
}

// Two learners from the same seed, fed the same batches (with target updates in between), end
// bit-identical: all four networks, both optimisers and the losses; with 1 thread and with a
// pool of 2.
TEST(DdpgLearnerTest, SameSeedRunsAreBitIdentical) {
  for (int threads : {1, 2}) {
    SCOPED_TRACE(threads);
    ThreadPool pool_a(threads), pool_b(threads);
    auto a = make_learner(small_settings(), &pool_a);
    auto b = make_learner(small_settings(), &pool_b);
    LocalReducer reducer;
    for (int step = 0; step < 4; ++step) {
      const UpdateBatch batch = make_batch(step % 2 == 1, 100 + step);
      const UpdateLosses la = a->update(batch, reducer);
      const UpdateLosses lb = b->update(batch, reducer);
      EXPECT_EQ(la.actor, lb.actor);
      EXPECT_EQ(la.critic, lb.critic);
      if (step % 2 == 1) {
        a->update_targets();
        b->update_targets();
      }
    }
    EXPECT_EQ(a->actor().parameters(), b->actor().parameters());
    EXPECT_EQ(a->critic().parameters(), b->critic().parameters());
    EXPECT_EQ(a->target_actor().parameters(), b->target_actor().parameters());
    EXPECT_EQ(a->target_critic().parameters(), b->target_critic().parameters());
    EXPECT_EQ(a->actor_optimizer().second_moment(), b->actor_optimizer().second_moment());
    EXPECT_EQ(a->critic_optimizer().first_moment(), b->critic_optimizer().first_moment());
    EXPECT_EQ(a->actor_gradients(), b->actor_gradients());
  }
}

// ---------------------------------------------------------------------------------------------
// Construction, Adam steps, targets, acting
// ---------------------------------------------------------------------------------------------

// The reference's defaults, and the construction: actor then critic from the stream, targets hard
// copies.
TEST(DdpgLearnerTest, DefaultsAndConstruction) {
  const DdpgSettings defaults;
  EXPECT_EQ(defaults.hidden_size, 256);
  EXPECT_EQ(defaults.hidden_layers, 3);
  EXPECT_FLOAT_EQ(defaults.actor_learning_rate, 1e-3f);
  EXPECT_FLOAT_EQ(defaults.critic_learning_rate, 1e-3f);
  EXPECT_FLOAT_EQ(defaults.gamma, 0.98f);
  EXPECT_FLOAT_EQ(defaults.tau, 0.05f);
  EXPECT_FLOAT_EQ(defaults.action_l2, 1.0f);

  auto learner = make_learner();
  EXPECT_EQ(learner->target_actor().parameters(), learner->actor().parameters());
  EXPECT_EQ(learner->target_critic().parameters(), learner->critic().parameters());
  Random same(kSeed);
  Mlp actor(kState, {16, 16, kAct}, Activation::kRelu, Activation::kTanh);
  Mlp critic(kState + kAct, {16, 16, 1}, Activation::kRelu, Activation::kIdentity);
  actor.initialize(same);
  critic.initialize(same);
  EXPECT_EQ(learner->actor().parameters(), actor.parameters());
  EXPECT_EQ(learner->critic().parameters(), critic.parameters());
  EXPECT_EQ(learner->actor().layers().back().activation(), Activation::kTanh);
  EXPECT_EQ(learner->critic().layers().back().activation(), Activation::kIdentity);
  EXPECT_FLOAT_EQ(learner->actor_optimizer().settings().learning_rate, 1e-3f);
}

// Parameter counts of the reference's networks (models.py) for the real sizes with the default
// settings.
TEST(DdpgLearnerTest, ParameterCountsMatchSpec) {
  Random random(1);
  const DdpgLearner push(25, 3, 4, 2, 1, random);
  EXPECT_EQ(push.actor().parameter_count(), 140036);
  EXPECT_EQ(push.critic().parameter_count(), 140289);
  EXPECT_EQ(push.target_actor().parameter_count(), 140036);
  EXPECT_EQ(push.target_critic().parameter_count(), 140289);
  const DdpgLearner reach(10, 3, 4, 2, 1, random);
  EXPECT_EQ(reach.actor().parameter_count(), 136196);
  EXPECT_EQ(reach.critic().parameter_count(), 136449);
}

// update() takes one Adam step on each network from the gradients it reports (the actor's from
// the pre-update critic), and leaves the targets alone.
TEST(DdpgLearnerTest, UpdateAppliesOneAdamStepPerNetwork) {
  auto learner = make_learner();
  Mlp actor = learner->actor(), critic = learner->critic();
  const Vector target_actor = learner->target_actor().parameters();
  const Vector target_critic = learner->target_critic().parameters();
  LocalReducer reducer;
  learner->update(make_batch(true), reducer);
  EXPECT_EQ(learner->actor_optimizer().step_count(), 1);
  EXPECT_EQ(learner->critic_optimizer().step_count(), 1);
  Adam actor_adam(actor.parameter_count(), AdamSettings{.learning_rate = 1e-3f});
  Adam critic_adam(critic.parameter_count(), AdamSettings{.learning_rate = 1e-3f});
  actor.update(actor_adam, learner->actor_gradients());
  critic.update(critic_adam, learner->critic_gradients());
  EXPECT_EQ(learner->actor().parameters(), actor.parameters());
  EXPECT_EQ(learner->critic().parameters(), critic.parameters());
  EXPECT_EQ(learner->target_actor().parameters(), target_actor);
  EXPECT_EQ(learner->target_critic().parameters(), target_critic);
}

// update_targets(): target = 0.05 online + 0.95 target for both networks, element by element in
// float.
TEST(DdpgLearnerTest, UpdateTargetsIsSoftUpdate) {
  auto learner = make_learner();
  LocalReducer reducer;
  learner->update(make_batch(true), reducer);
  learner->update(make_batch(false), reducer);
  const Vector actor = learner->actor().parameters(), critic = learner->critic().parameters();
  const Vector target_actor = learner->target_actor().parameters();
  const Vector target_critic = learner->target_critic().parameters();
  ASSERT_NE(actor, target_actor);
  learner->update_targets();
  for (Eigen::Index i = 0; i < actor.size(); ++i)
    ASSERT_TRUE(
        is_soft_update(learner->target_actor().parameters()[i], actor[i], target_actor[i], 0.05f))
        << "actor parameter " << i;
  for (Eigen::Index i = 0; i < critic.size(); ++i)
    ASSERT_TRUE(is_soft_update(learner->target_critic().parameters()[i], critic[i],
                               target_critic[i], 0.05f))
        << "critic parameter " << i;
  EXPECT_EQ(learner->actor().parameters(), actor);  // the online networks are unchanged
  EXPECT_EQ(learner->critic().parameters(), critic);
}

// act() is the actor's forward pass: equal to running the actor through a workspace, and to the
// double forward pass; actions lie in (-1, 1).
TEST(DdpgLearnerTest, ActEqualsActorForward) {
  auto learner = make_learner();
  LocalReducer reducer;
  learner->update(make_batch(true), reducer);  // act with trained, not initial, parameters
  Random random(31);
  Matrix states(kState, 8);
  fill_uniform(states, random, -5.0, 5.0);
  Matrix actions(kAct, 8);
  learner->act(states, actions);

  MlpWorkspace workspace(learner->actor(), 8);
  workspace.input(8) = states;
  learner->actor().forward(workspace, 8);
  EXPECT_EQ(actions, Matrix(workspace.output(8)));
  const Reference reference(*learner, make_batch(true));
  const MatrixXd expected = reference.actor_shape.forward(reference.actor, states.cast<double>());
  EXPECT_LT((actions.cast<double>() - expected).cwiseAbs().maxCoeff(), 1e-5);
  EXPECT_LT(actions.cwiseAbs().maxCoeff(), 1.0f);
  // Fewer columns than the act workspace holds: the same actions up to float round-off (Eigen's
  // products round differently for different batch widths).
  Matrix three(kAct, 3);
  learner->act(states.leftCols(3), three);
  EXPECT_LT((three - actions.leftCols(3)).cwiseAbs().maxCoeff(), 1e-6f);
}

// Wrong shapes and oversized batches are std::invalid_argument.
TEST(DdpgLearnerTest, Errors) {
  auto learner = make_learner();
  Matrix actions(kAct, 2), states(kState, 2);
  states.setZero();
  Matrix wrong_states(kState + 1, 2), wrong_actions(kAct - 1, 2), wrong_columns(kAct, 3);
  EXPECT_THROW(learner->act(wrong_states, actions), std::invalid_argument);
  EXPECT_THROW(learner->act(states, wrong_actions), std::invalid_argument);
  EXPECT_THROW(learner->act(states, wrong_columns), std::invalid_argument);
  Matrix many_states = Matrix::Zero(kState, 9), many_actions(kAct, 9);  // act holds 8
  EXPECT_THROW(learner->act(many_states, many_actions), std::invalid_argument);

  LocalReducer reducer;
  const UpdateBatch too_big(kObs, kGoal, kAct, 3, kPerWorker);  // 18 > 12 columns
  EXPECT_THROW(learner->update(too_big, reducer), std::invalid_argument);
  const UpdateBatch wrong_sizes(kObs + 1, kGoal, kAct, kWorkers, kPerWorker);
  EXPECT_THROW(learner->update(wrong_sizes, reducer), std::invalid_argument);
  const UpdateBatch wrong_action(kObs, kGoal, kAct + 1, kWorkers, kPerWorker);
  EXPECT_THROW(learner->update(wrong_action, reducer), std::invalid_argument);
}

}  // namespace
}  // namespace nsr::rl
