#include "rl/normalizer.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <stdexcept>
#include <string>
#include <utility>

// A note on accuracy. The reference keeps every quantity in numpy float32. Here the sums and the
// count are accumulated in double and mean and std computed in double, then rounded to float32
// (what the networks consume). Over a full run a float32 total_sumsq absorbs ~10^5 samples and
// loses digits in total_sumsq / total_count - mean^2 (a difference of nearly equal numbers for
// positions far from 0); the double sums avoid that. The results equal the reference's up to
// float32 rounding wherever the reference itself is accurate.

namespace nsr::rl {
namespace {

constexpr char kMagic[8] = {'N', 'S', 'R', 'N', 'O', 'R', 'M', '1'};

// Raw binary writing and reading of plain values and vectors.
template <typename T>
void write_value(std::ostream& out, const T& value) {
  out.write(reinterpret_cast<const char*>(&value), sizeof(T));
}

template <typename Derived>
void write_vector(std::ostream& out, const Eigen::MatrixBase<Derived>& v) {
  out.write(reinterpret_cast<const char*>(v.derived().data()),
            std::streamsize(v.size() * sizeof(typename Derived::Scalar)));
}

template <typename T>
T read_value(std::istream& in) {
  T value{};
  in.read(reinterpret_cast<char*>(&value), sizeof(T));
  return value;
}

template <typename Derived>
void read_vector(std::istream& in, Eigen::MatrixBase<Derived>& v) {
  in.read(reinterpret_cast<char*>(v.derived().data()),
          std::streamsize(v.size() * sizeof(typename Derived::Scalar)));
}

void check_read(const std::istream& in) {
  if (!in) throw std::runtime_error("normalizer checkpoint: record is truncated");
}

}  // namespace

// ---------------------------------------------------------------------------------------------
// Construction
// ---------------------------------------------------------------------------------------------

Normalizer::Normalizer(int size, float eps, float clip) : size_(size), eps_(eps), clip_(clip) {
  if (size < 1)
    throw std::invalid_argument("Normalizer: size must be positive, got " + std::to_string(size));
  if (!(eps > 0.0f)) throw std::invalid_argument("Normalizer: eps must be positive");
  if (!(clip > 0.0f)) throw std::invalid_argument("Normalizer: clip must be positive");
  local_.sum = Eigen::VectorXd::Zero(size);
  local_.sumsq = Eigen::VectorXd::Zero(size);
  local_.count = 0.0;
  total_sum_ = Eigen::VectorXd::Zero(size);
  total_sumsq_ = Eigen::VectorXd::Zero(size);
  total_count_ = 1.0;
  mean_ = Vector::Zero(size);
  std_ = Vector::Ones(size);
}

// ---------------------------------------------------------------------------------------------
// Statistics
// ---------------------------------------------------------------------------------------------

void Normalizer::accumulate(ConstMatrixRef samples) {
  if (samples.rows() != size_)
    throw std::invalid_argument("Normalizer::accumulate: samples have " +
                                std::to_string(samples.rows()) + " rows, expected " +
                                std::to_string(size_));
  for (Eigen::Index j = 0; j < samples.cols(); ++j) {
    for (int i = 0; i < size_; ++i) {
      const double x = samples(i, j);
      local_.sum(i) += x;
      local_.sumsq(i) += x * x;
    }
  }
  local_.count += double(samples.cols());
}

void Normalizer::clear_local() {
  local_.sum.setZero();
  local_.sumsq.setZero();
  local_.count = 0.0;
}

void Normalizer::add_to_totals(const LocalStatistics& averaged) {
  if (averaged.sum.size() != size_ || averaged.sumsq.size() != size_)
    throw std::invalid_argument("Normalizer::add_to_totals: statistics have size " +
                                std::to_string(averaged.sum.size()) + ", expected " +
                                std::to_string(size_));
  total_sum_ += averaged.sum;
  total_sumsq_ += averaged.sumsq;
  total_count_ += averaged.count;
  recompute_mean_and_std();
}

void Normalizer::recompute_stats(int num_workers) {
  if (num_workers < 1)
    throw std::invalid_argument("Normalizer::recompute_stats: num_workers must be positive");
  const double scale = 1.0 / double(num_workers);
  total_sum_ += scale * local_.sum;
  total_sumsq_ += scale * local_.sumsq;
  total_count_ += scale * local_.count;
  recompute_mean_and_std();
  clear_local();
}

Normalizer::LocalStatistics Normalizer::average(std::span<const LocalStatistics* const> workers) {
  if (workers.empty()) throw std::invalid_argument("Normalizer::average: no workers");
  const Eigen::Index size = workers.front()->sum.size();
  LocalStatistics result{Eigen::VectorXd::Zero(size), Eigen::VectorXd::Zero(size), 0.0};
  for (const LocalStatistics* worker : workers) {
    if (worker->sum.size() != size || worker->sumsq.size() != size)
      throw std::invalid_argument("Normalizer::average: workers' statistics differ in size");
    result.sum += worker->sum;
    result.sumsq += worker->sumsq;
    result.count += worker->count;
  }
  const double scale = 1.0 / double(workers.size());
  result.sum *= scale;
  result.sumsq *= scale;
  result.count *= scale;
  return result;
}

void Normalizer::recompute_mean_and_std() {
  const double eps_squared = double(eps_) * double(eps_);
  for (int i = 0; i < size_; ++i) {
    const double mean = total_sum_(i) / total_count_;
    const double variance = std::max(eps_squared, total_sumsq_(i) / total_count_ - mean * mean);
    mean_(i) = float(mean);
    std_(i) = float(std::sqrt(variance));
  }
}

// ---------------------------------------------------------------------------------------------
// Normalising
// ---------------------------------------------------------------------------------------------

void Normalizer::normalize(ConstMatrixRef raw, MatrixRef out) const {
  if (raw.rows() != size_ || out.rows() != size_ || out.cols() != raw.cols())
    throw std::invalid_argument("Normalizer::normalize: expected " + std::to_string(size_) +
                                " x n input and output of the same shape, got " +
                                std::to_string(raw.rows()) + " x " + std::to_string(raw.cols()) +
                                " and " + std::to_string(out.rows()) + " x " +
                                std::to_string(out.cols()));
  // Element-wise, so raw and out may alias.
  for (Eigen::Index j = 0; j < raw.cols(); ++j) {
    for (int i = 0; i < size_; ++i) {
      const float z = (raw(i, j) - mean_(i)) / std_(i);
      out(i, j) = std::clamp(z, -clip_, clip_);
    }
  }
}

void Normalizer::clip_raw(MatrixRef x, float limit) { x = x.cwiseMax(-limit).cwiseMin(limit); }

// ---------------------------------------------------------------------------------------------
// Checkpoints
// ---------------------------------------------------------------------------------------------

void Normalizer::save(std::ostream& out) const {
  out.write(kMagic, sizeof(kMagic));
  write_value(out, std::int32_t(size_));
  write_value(out, eps_);
  write_value(out, clip_);
  write_vector(out, local_.sum);
  write_vector(out, local_.sumsq);
  write_value(out, local_.count);
  write_vector(out, total_sum_);
  write_vector(out, total_sumsq_);
  write_value(out, total_count_);
  write_vector(out, mean_);
  write_vector(out, std_);
  if (!out) throw std::runtime_error("normalizer checkpoint: write failed");
}

void Normalizer::load(std::istream& in) {
  char magic[sizeof(kMagic)] = {};
  in.read(magic, sizeof(magic));
  check_read(in);
  if (std::memcmp(magic, kMagic, sizeof(kMagic)) != 0)
    throw std::runtime_error("normalizer checkpoint: not a normalizer record");
  const auto size = read_value<std::int32_t>(in);
  const auto eps = read_value<float>(in);
  const auto clip = read_value<float>(in);
  check_read(in);
  if (size != size_)
    throw std::runtime_error("normalizer checkpoint: saved size " + std::to_string(size) +
                             " differs from this normalizer's size " + std::to_string(size_));
  if (eps != eps_ || clip != clip_)
    throw std::runtime_error("normalizer checkpoint: saved eps/clip " + std::to_string(eps) + "/" +
                             std::to_string(clip) + " differ from this normalizer's " +
                             std::to_string(eps_) + "/" + std::to_string(clip_));
  // Read into copies, so a truncated record leaves the state unchanged.
  LocalStatistics local{Eigen::VectorXd(size_), Eigen::VectorXd(size_), 0.0};
  Eigen::VectorXd total_sum(size_), total_sumsq(size_);
  Vector mean(size_), deviation(size_);
  read_vector(in, local.sum);
  read_vector(in, local.sumsq);
  local.count = read_value<double>(in);
  read_vector(in, total_sum);
  read_vector(in, total_sumsq);
  const auto total_count = read_value<double>(in);
  read_vector(in, mean);
  read_vector(in, deviation);
  check_read(in);
  local_ = std::move(local);
  total_sum_ = std::move(total_sum);
  total_sumsq_ = std::move(total_sumsq);
  total_count_ = total_count;
  mean_ = std::move(mean);
  std_ = std::move(deviation);
}

}  // namespace nsr::rl
