#pragma once
// The run that tests/rl/mpi_equivalence_test compares between processes and threads: a small
// DDPG+HER / NSR Trainer on PointGoalEnv (no physics), 2 cycles x 10 updates of batch 64 per
// worker, networks of 3 x 64, evaluated after every cycle. Shared by the MPI program
// (mpi_equivalence_main, one worker per process under MpiReducer) and the in-process runs of the
// test (K workers under LocalReducer), with the record both write: raw float32 values, in order,
//   initial actor, initial critic parameters,
//   final actor, critic, target actor, target critic parameters,
//   observation mean, std, goal mean, std,
//   the success rate of each cycle's evaluation (as float32).

#include <cstdint>
#include <fstream>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include "rl/point_goal_env.h"
#include "rl/reducer.h"
#include "rl/tensor.h"
#include "rl/trainer.h"
#include "rl/trainer_settings.h"

namespace nsr::rl::mpi_equivalence {

// ---------------------------------------------------------------------------------------------
// The run
// ---------------------------------------------------------------------------------------------

// The settings of the run with `workers` in-process workers and `threads` threads.
inline TrainerSettings settings(int workers, int threads = 1) {
  TrainerSettings s;
  s.workers = workers;
  s.threads = threads;
  s.rollouts_per_worker = 1;
  s.epochs = 1;
  s.cycles_per_epoch = 2;
  s.updates_per_cycle = 10;
  s.batch_size = 64;  // at least the 50 normaliser samples of an episode (HerSampler's limit)
  s.buffer_transitions = 5000;
  s.evaluation_episodes_per_worker = 10;
  s.evaluate_every_cycle_epochs = 1;  // evaluate after both cycles
  s.weighting = WeightingMode::kNsr;
  s.ddpg.hidden_size = 64;
  s.rnd.hidden_size = 32;
  s.seed = 123;
  return s;
}

// The point task of worker `global_index`: a threshold of 0.1 m so that evaluations succeed
// sometimes; seeded by its index (the trainer reseeds it every cycle anyway).
inline std::unique_ptr<GoalEnv> make_env(int global_index) {
  PointGoalEnvConfig config;
  config.distance_threshold_m = 0.1;
  return std::make_unique<PointGoalEnv>(config, std::uint64_t(1000 + global_index));
}

// Appends the values of `block` to `record`.
inline void append(std::vector<float>& record, const Vector& block) {
  record.insert(record.end(), block.data(), block.data() + block.size());
}

// Builds the trainer of the run (`reducer` null: alone), trains it and returns its record.
inline std::vector<float> run(int workers, Reducer* reducer, int threads = 1) {
  Trainer trainer(settings(workers, threads), make_env, reducer);
  std::vector<float> record;
  append(record, trainer.learner().actor().parameters());
  append(record, trainer.learner().critic().parameters());
  std::vector<float> successes;
  trainer.train([&](const CycleReport& report) {
    if (report.evaluated) successes.push_back(float(report.success_rate));
    return true;
  });
  const DdpgLearner& learner = trainer.learner();
  for (const Mlp* network :
       {&learner.actor(), &learner.critic(), &learner.target_actor(), &learner.target_critic()})
    append(record, network->parameters());
  for (const Normalizer* normalizer :
       {&trainer.observation_normalizer(), &trainer.goal_normalizer()}) {
    append(record, normalizer->mean());
    append(record, normalizer->std());
  }
  record.insert(record.end(), successes.begin(), successes.end());
  return record;
}

// ---------------------------------------------------------------------------------------------
// Record files
// ---------------------------------------------------------------------------------------------

// Writes `record` as raw float32 to `path`. Throws std::runtime_error when it cannot.
inline void write_record(const std::string& path, const std::vector<float>& record) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out.write(reinterpret_cast<const char*>(record.data()),
            std::streamsize(record.size() * sizeof(float)));
  if (!out) throw std::runtime_error("mpi_equivalence: cannot write " + path);
}

// Reads a record written by write_record. Throws std::runtime_error when it cannot.
inline std::vector<float> read_record(const std::string& path) {
  std::ifstream in(path, std::ios::binary | std::ios::ate);
  if (!in) throw std::runtime_error("mpi_equivalence: cannot read " + path);
  const std::streamsize bytes = in.tellg();
  if (bytes % std::streamsize(sizeof(float)) != 0)
    throw std::runtime_error("mpi_equivalence: " + path + " is not a float32 record");
  std::vector<float> record(std::size_t(bytes) / sizeof(float));
  in.seekg(0);
  in.read(reinterpret_cast<char*>(record.data()), bytes);
  if (!in) throw std::runtime_error("mpi_equivalence: cannot read " + path);
  return record;
}

// The file of rank `rank` for the output path `path`: the path itself for rank 0, else
// path + ".rank<rank>".
inline std::string rank_path(const std::string& path, int rank) {
  return rank == 0 ? path : path + ".rank" + std::to_string(rank);
}

}  // namespace nsr::rl::mpi_equivalence
