#include "rl/ddpg_learner.h"

#include <algorithm>
#include <stdexcept>
#include <string>

#include "rl/parameter_io.h"

namespace nsr::rl {

namespace {

// The hidden layers then the output layer.
std::vector<int> layer_sizes(const DdpgSettings& settings, int output_size) {
  std::vector<int> sizes(settings.hidden_layers, settings.hidden_size);
  sizes.push_back(output_size);
  return sizes;
}

}  // namespace

// ---------------------------------------------------------------------------------------------
// Construction
// ---------------------------------------------------------------------------------------------

DdpgLearner::Workspaces::Workspaces(const DdpgLearner& learner, Eigen::Index columns)
    : actor(learner.actor_, columns),
      critic(learner.critic_, 2 * columns),  // [x, a] and [x, pi(x)] side by side
      target_actor(learner.target_actor_, columns),
      target_critic(learner.target_critic_, columns) {}

DdpgLearner::DdpgLearner(int observation_size, int goal_size, int action_size,
                         Eigen::Index max_update_columns, Eigen::Index max_act_columns,
                         Random& random, DdpgSettings settings, ThreadPool* threads)
    : settings_(settings),
      observation_size_(observation_size),
      goal_size_(goal_size),
      action_size_(action_size),
      actor_(observation_size + goal_size, layer_sizes(settings, action_size), Activation::kRelu,
             Activation::kTanh),
      critic_(observation_size + goal_size + action_size, layer_sizes(settings, 1),
              Activation::kRelu, Activation::kIdentity),
      target_actor_(actor_.input_size(), layer_sizes(settings, action_size), Activation::kRelu,
                    Activation::kTanh),
      target_critic_(critic_.input_size(), layer_sizes(settings, 1), Activation::kRelu,
                     Activation::kIdentity),
      actor_adam_(actor_.parameter_count(), {.learning_rate = settings.actor_learning_rate}),
      critic_adam_(critic_.parameter_count(), {.learning_rate = settings.critic_learning_rate}),
      threads_(threads),
      act_workspace_(actor_, max_act_columns),
      actor_gradients_(Vector::Zero(actor_.parameter_count())),
      critic_gradients_(Vector::Zero(critic_.parameter_count())) {
  actor_.initialize(random);
  critic_.initialize(random);
  target_actor_.copy_parameters_from(actor_);
  target_critic_.copy_parameters_from(critic_);
  const int thread_count = threads_ ? threads_->size() : 1;
  const Eigen::Index share = (max_update_columns + thread_count - 1) / thread_count;
  for (int t = 0; t < thread_count; ++t)
    workspaces_.push_back(std::make_unique<Workspaces>(*this, share));
}

// ---------------------------------------------------------------------------------------------
// Acting
// ---------------------------------------------------------------------------------------------

void DdpgLearner::act(ConstMatrixRef states, MatrixRef actions) {
  const Eigen::Index n = states.cols();
  if (states.rows() != actor_.input_size() || actions.rows() != action_size_ || actions.cols() != n)
    throw std::invalid_argument("DdpgLearner::act: states or actions have the wrong shape");
  act_workspace_.input(n) = states;
  actor_.forward(act_workspace_, n);
  actions = act_workspace_.output(n);
}

// ---------------------------------------------------------------------------------------------
// Learning
// ---------------------------------------------------------------------------------------------

void DdpgLearner::accumulate(const UpdateBatch& batch, Eigen::Index begin, Eigen::Index end,
                             Workspaces& ws) const {
  const Eigen::Index n = end - begin;
  ws.actor.zero_gradients();
  ws.critic.zero_gradients();
  ws.actor_loss = ws.critic_loss = 0.0;
  if (n <= 0) return;
  const int state_size = observation_size_ + goal_size_;
  // Each worker's losses are means over its B samples; the workers' losses are summed.
  const float per_sample = 1.0f / float(batch.batch_per_worker);
  const float clip_return = 1.0f / (1.0f - settings_.gamma);

  // The target y = clamp(r + gamma Q'(x', pi'(x')), -1/(1-gamma), 0), without gradient.
  ws.target_actor.input(n) = batch.next_states.middleCols(begin, n);
  target_actor_.forward(ws.target_actor, n);
  MatrixRef target_critic_input = ws.target_critic.input(n);
  target_critic_input.topRows(state_size) = batch.next_states.middleCols(begin, n);
  target_critic_input.bottomRows(action_size_) = ws.target_actor.output(n);
  target_critic_.forward(ws.target_critic, n);
  // (kept in the target critic's output gradient buffer, which no backward pass uses)
  MatrixRef y = ws.target_critic.output_gradient(n);
  y = ((batch.rewards.segment(begin, n).transpose().array() +
        settings_.gamma * ws.target_critic.output(n).array())
           .max(-clip_return)
           .min(0.0f))
          .matrix();

  // pi(x), then the critic on [x, a] (columns 0..n-1) and [x, pi(x)] (columns n..2n-1).
  ws.actor.input(n) = batch.states.middleCols(begin, n);
  actor_.forward(ws.actor, n);
  MatrixRef critic_input = ws.critic.input(2 * n);
  critic_input.topLeftCorner(state_size, n) = batch.states.middleCols(begin, n);
  critic_input.topRightCorner(state_size, n) = batch.states.middleCols(begin, n);
  critic_input.bottomLeftCorner(action_size_, n) = batch.actions.middleCols(begin, n);
  critic_input.bottomRightCorner(action_size_, n) = ws.actor.output(n);
  critic_.forward(ws.critic, 2 * n);

  // dL/dQ: critic columns -2 wc^2 (y - Q) / B; actor columns -wa / B.
  ConstMatrixRef q = ws.critic.output(2 * n);
  MatrixRef dq = ws.critic.output_gradient(2 * n);
  const auto wc = batch.critic_weights.segment(begin, n).transpose().array();
  const auto wa = batch.actor_weights.segment(begin, n).transpose().array();
  const auto td = (y.array() - q.leftCols(n).array()) * wc;  // wc (y - Q)
  ws.critic_loss = double(td.square().sum()) * per_sample;
  dq.leftCols(n) = (-2.0f * per_sample) * (td * wc).matrix();
  dq.rightCols(n) = (-per_sample) * wa.matrix();
  ConstMatrixRef pi = ws.actor.output(n);
  const auto penalty = batch.action_penalty_weights.segment(begin, n).transpose().array();
  ws.actor_loss = -double((wa * q.rightCols(n).array()).sum()) * per_sample +
                  double(settings_.action_l2) *
                      double((penalty * pi.colwise().squaredNorm().array()).sum()) * per_sample /
                      double(action_size_);
  // Critic parameter gradients from the [x, a] columns only; dQ/da for all columns.
  critic_.backward(ws.critic, 2 * n, n, state_size, action_size_);

  // Actor: dL/dpi = dQ/da (through the actor columns) + the L2 term's 2 l2 p pi / (B act).
  MatrixRef dpi = ws.actor.output_gradient(n);
  dpi = pi * (2.0f * settings_.action_l2 * per_sample / float(action_size_));
  dpi.array().rowwise() *= penalty;
  dpi += ws.critic.input_gradient(2 * n, action_size_).rightCols(n);
  actor_.backward(ws.actor, n, n);
}

UpdateLosses DdpgLearner::update(const UpdateBatch& batch, Reducer& reducer) {
  const Eigen::Index columns = batch.columns();
  const int thread_count = int(workspaces_.size());
  if (batch.states.rows() != actor_.input_size() || batch.actions.rows() != action_size_ ||
      batch.next_states.rows() != batch.states.rows() || batch.next_states.cols() != columns ||
      batch.actions.cols() != columns || batch.rewards.size() != columns ||
      batch.critic_weights.size() != columns || batch.actor_weights.size() != columns ||
      batch.action_penalty_weights.size() != columns ||
      columns != Eigen::Index(batch.workers) * batch.batch_per_worker ||
      columns > workspaces_.front()->actor.max_batch() * thread_count)
    throw std::invalid_argument("DdpgLearner::update: batch of " + std::to_string(columns) +
                                " columns does not fit the learner's sizes");
  const Eigen::Index share = (columns + thread_count - 1) / thread_count;
  auto run_share = [&](int t) {
    const Eigen::Index begin = std::min(columns, t * share);
    const Eigen::Index end = std::min(columns, begin + share);
    accumulate(batch, begin, end, *workspaces_[t]);
  };
  if (threads_ && thread_count > 1) {
    threads_->run(run_share);
  } else {
    run_share(0);
  }
  // Sum the shares in thread order (the same result for any scheduling), then over processes.
  UpdateLosses losses;
  actor_gradients_.setZero();
  critic_gradients_.setZero();
  for (const auto& ws : workspaces_) {
    actor_gradients_ += ws->actor.gradients();
    critic_gradients_ += ws->critic.gradients();
    losses.actor += ws->actor_loss;
    losses.critic += ws->critic_loss;
  }
  reducer.sum(actor_gradients_.data(), long(actor_gradients_.size()));
  reducer.sum(critic_gradients_.data(), long(critic_gradients_.size()));
  actor_.update(actor_adam_, actor_gradients_);
  critic_.update(critic_adam_, critic_gradients_);
  losses.actor /= double(batch.workers);
  losses.critic /= double(batch.workers);
  return losses;
}

void DdpgLearner::update_targets() {
  target_actor_.soft_update_from(actor_, settings_.tau);
  target_critic_.soft_update_from(critic_, settings_.tau);
}

// ---------------------------------------------------------------------------------------------
// Checkpoint state
// ---------------------------------------------------------------------------------------------

void DdpgLearner::save(std::ostream& out) const {
  write_block(out, actor_.parameters());
  write_block(out, critic_.parameters());
  write_block(out, target_actor_.parameters());
  write_block(out, target_critic_.parameters());
  actor_adam_.save(out);
  critic_adam_.save(out);
}

void DdpgLearner::load(std::istream& in) {
  read_block(in, actor_.parameters(), "actor network");
  read_block(in, critic_.parameters(), "critic network");
  read_block(in, target_actor_.parameters(), "target actor network");
  read_block(in, target_critic_.parameters(), "target critic network");
  actor_adam_.load(in);
  critic_adam_.load(in);
}

}  // namespace nsr::rl
