#include "rl/random_network_distillation.h"

#include <stdexcept>

#include "rl/parameter_io.h"

namespace nsr::rl {

RandomNetworkDistillation::RandomNetworkDistillation(int input_size, Eigen::Index max_batch,
                                                     Random& random, RndSettings settings)
    : target_(input_size, {settings.hidden_size, settings.hidden_size}, Activation::kRelu,
              Activation::kIdentity),
      predictor_(input_size, {settings.hidden_size, settings.hidden_size, settings.hidden_size},
                 Activation::kRelu, Activation::kIdentity),
      target_workspace_(target_, max_batch),
      predictor_workspace_(predictor_, max_batch),
      adam_(predictor_.parameter_count(), AdamSettings{.learning_rate = settings.learning_rate}),
      difference_(Matrix::Zero(settings.hidden_size, max_batch)) {
  target_.initialize(random);
  predictor_.initialize(random);
}

void RandomNetworkDistillation::compute_novelty(ConstMatrixRef inputs, VectorRef novelty) {
  const Eigen::Index n = inputs.cols();
  if (novelty.size() != n)
    throw std::invalid_argument(
        "RandomNetworkDistillation: novelty vector size differs from batch");
  target_workspace_.input(n) = inputs;
  predictor_workspace_.input(n) = inputs;
  target_.forward(target_workspace_, n);
  predictor_.forward(predictor_workspace_, n);
  difference_.leftCols(n) = target_workspace_.output(n) - predictor_workspace_.output(n);
  novelty = difference_.leftCols(n).colwise().squaredNorm().transpose();
  batch_size_ = n;
}

float RandomNetworkDistillation::train() {
  const Eigen::Index n = batch_size_;
  if (n == 0) throw std::logic_error("RandomNetworkDistillation::train before compute_novelty");
  // loss = (1/n) sum_i sum_k d_ik^2 with d = target - predictor: dloss/dpredictor = -2 d / n.
  const float loss = difference_.leftCols(n).squaredNorm() / float(n);
  predictor_workspace_.output_gradient(n) = (-2.0f / float(n)) * difference_.leftCols(n);
  predictor_workspace_.zero_gradients();
  predictor_.backward(predictor_workspace_, n, n);
  predictor_.update(adam_, predictor_workspace_.gradients());
  return loss;
}

void RandomNetworkDistillation::save(std::ostream& out) const {
  write_block(out, target_.parameters());
  write_block(out, predictor_.parameters());
  adam_.save(out);
}

void RandomNetworkDistillation::load(std::istream& in) {
  read_block(in, target_.parameters(), "RND target network");
  read_block(in, predictor_.parameters(), "RND predictor network");
  adam_.load(in);
}

}  // namespace nsr::rl
