// Tests of the YAML experiment configs: defaults (the NSR reference's), a full config, bases
// (chained, relative, cycles), one-line errors naming the file, the 1-based line and the key (or
// the override), overrides, to_yaml round trips and the mapping onto rl::TrainerSettings.

#include "experiments/experiment_config.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "rl/trainer_settings.h"
#include "tests/experiments/scratch_folder.h"

namespace nsr::experiments {
namespace {

namespace fs = std::filesystem;

// ---------------------------------------------------------------------------------------------
// Fixture: a fresh temporary folder per test
// ---------------------------------------------------------------------------------------------

class ExperimentConfigTest : public ::testing::Test {
 protected:
  // Creates <temp>/nsr_experiment_config_test_<pid>_<test name>/.
  void SetUp() override {
    folder_ = nsr::test_support::fresh_test_folder("nsr_experiment_config_test");
  }
  // Removes the folder.
  void TearDown() override {
    std::error_code ignored;
    fs::remove_all(folder_, ignored);
  }

  // Writes `text` to `name` (relative to the folder, subfolders created) and returns its path.
  std::string write(const std::string& name, const std::string& text) const {
    const fs::path path = folder_ / name;
    fs::create_directories(path.parent_path());
    std::ofstream(path, std::ios::binary) << text;
    return path.string();
  }
  // The path of `name` in the folder (which need not exist).
  std::string path_of(const std::string& name) const { return (folder_ / name).string(); }

  fs::path folder_;  // this test's files
};

// The message of the ConfigError that `action` throws ("no error" if none).
template <typename Action>
std::string error_of(Action&& action) {
  try {
    action();
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "no error";
}

// The message of loading `path` with `overrides`.
std::string load_error(const std::string& path, const std::vector<std::string>& overrides = {}) {
  return error_of([&] { load_experiment_config(path, overrides); });
}

// A config with every field away from its default (and awkward strings and doubles).
ExperimentConfig unusual_config() {
  ExperimentConfig config;
  config.name = "my run: \"quoted\" #1";
  config.runs_dir = "null";
  config.task = "FetchSlideDense";
  config.method = "random_scalar";
  config.label = "random scalar: a 'label'";
  config.seed = 18446744073709551615ull;
  config.workers = 3;
  config.rollouts_per_worker = 2;
  config.epochs = 7;
  config.cycles_per_epoch = 11;
  config.updates_per_cycle = 0;
  config.batch_size = 33;
  config.buffer_size = 12345;
  config.buffer_overwrite = "random";
  config.replay_k = 0;
  config.actor_lr = 0.1;
  config.critic_lr = 1.0 / 3.0;
  config.rnd_lr = 1e-7;
  config.gamma = 0.999;
  config.tau = 1.0;
  config.action_l2 = 0.0;
  config.hidden_size = 17;
  config.hidden_layers = 1;
  config.rnd_hidden_size = 5;
  config.noise_eps = 0.0;
  config.random_eps = 1.0;
  config.weight_bias = -0.25;
  config.weight_min = 0.5;
  config.weight_max = 123456.789;
  config.evaluation_episodes = 0;
  config.evaluate_every_cycle_epochs = 4;
  config.reset_rejection = 2.0 / 3.0;
  config.threads = 16;
  config.checkpoint_every_epochs = 9;
  config.checkpoint_buffers = false;
  config.video_every_epochs = 3;
  config.video_episodes = 2;
  config.video_camera = "top, side";
  config.video_caption = true;
  config.video_required = false;
  return config;
}

// ---------------------------------------------------------------------------------------------
// Defaults and keys
// ---------------------------------------------------------------------------------------------

TEST_F(ExperimentConfigTest, DefaultsAreTheNsrReferenceSettingsOfFetchPush) {
  const ExperimentConfig config;
  const rl::TrainerSettings reference = rl::nsr_reference_settings("FetchPush");
  EXPECT_EQ(config.task, "FetchPush");
  EXPECT_EQ(config.method, "nsr");
  EXPECT_EQ(reference.weighting, rl::WeightingMode::kNsr);
  EXPECT_EQ(config.seed, reference.seed);
  EXPECT_EQ(config.workers, reference.workers);
  EXPECT_EQ(config.rollouts_per_worker, reference.rollouts_per_worker);
  EXPECT_EQ(config.epochs, reference.epochs);
  EXPECT_EQ(config.cycles_per_epoch, reference.cycles_per_epoch);
  EXPECT_EQ(config.updates_per_cycle, reference.updates_per_cycle);
  EXPECT_EQ(config.batch_size, reference.batch_size);
  EXPECT_EQ(config.buffer_size, reference.buffer_transitions);
  EXPECT_EQ(config.buffer_overwrite, "fifo");
  EXPECT_EQ(reference.overwrite, rl::OverwritePolicy::kFifo);
  EXPECT_EQ(config.replay_k, reference.replay_k);
  EXPECT_EQ(float(config.actor_lr), reference.ddpg.actor_learning_rate);
  EXPECT_EQ(float(config.critic_lr), reference.ddpg.critic_learning_rate);
  EXPECT_EQ(float(config.rnd_lr), reference.rnd.learning_rate);
  EXPECT_EQ(float(config.gamma), reference.ddpg.gamma);
  EXPECT_EQ(float(config.tau), reference.ddpg.tau);
  EXPECT_EQ(float(config.action_l2), reference.ddpg.action_l2);
  EXPECT_EQ(config.hidden_size, reference.ddpg.hidden_size);
  EXPECT_EQ(config.hidden_layers, reference.ddpg.hidden_layers);
  EXPECT_EQ(config.rnd_hidden_size, reference.rnd.hidden_size);
  EXPECT_EQ(config.noise_eps, reference.noise_eps);
  EXPECT_EQ(config.random_eps, reference.random_eps);
  EXPECT_EQ(float(config.weight_bias), reference.weighting_parameters.bias);
  EXPECT_EQ(float(config.weight_min), reference.weighting_parameters.min);
  EXPECT_EQ(float(config.weight_max), reference.weighting_parameters.max);
  EXPECT_EQ(config.evaluation_episodes, reference.evaluation_episodes_per_worker);
  EXPECT_EQ(config.evaluate_every_cycle_epochs, reference.evaluate_every_cycle_epochs);
  EXPECT_EQ(config.reset_rejection, reference.reset_rejection_threshold);
  EXPECT_EQ(config.threads, reference.threads);
  EXPECT_NO_THROW(validate(config, "defaults"));
}

TEST_F(ExperimentConfigTest, KeysAreEveryFieldOnceInToYamlOrder) {
  const std::vector<std::string>& keys = experiment_config_keys();
  EXPECT_EQ(keys.size(), 40u);  // every ExperimentConfig field but source_file
  EXPECT_EQ(keys.front(), "name");
  EXPECT_EQ(keys.back(), "video_required");
  for (const char* absent : {"base", "source_file"})
    EXPECT_EQ(std::count(keys.begin(), keys.end(), absent), 0) << absent;

  // to_yaml: a header comment, then exactly one line per key, in this order.
  std::istringstream yaml(to_yaml(ExperimentConfig{}));
  std::string line;
  ASSERT_TRUE(std::getline(yaml, line));
  EXPECT_TRUE(line.starts_with("# ")) << line;
  for (const std::string& key : keys) {
    ASSERT_TRUE(std::getline(yaml, line)) << key;
    EXPECT_TRUE(line.starts_with(key + ": ")) << line;
  }
  EXPECT_FALSE(std::getline(yaml, line)) << line;
}

TEST_F(ExperimentConfigTest, EmptyFileGivesTheDefaults) {
  const std::string path = write("empty.yaml", "# nothing but a comment\n");
  ExperimentConfig expected;
  expected.source_file = path;
  EXPECT_EQ(load_experiment_config(path), expected);
}

// ---------------------------------------------------------------------------------------------
// Loading files and bases
// ---------------------------------------------------------------------------------------------

TEST_F(ExperimentConfigTest, FullConfigLoads) {
  const std::string path = write("full.yaml", R"(# every key
name: push_counts
runs_dir: /tmp/runs
task: FetchPickAndPlace
method: counts
seed: 42
workers: 2
rollouts_per_worker: 2
epochs: 100
cycles_per_epoch: 10
updates_per_cycle: 80
batch_size: 128
buffer_size: 1000000
buffer_overwrite: random
replay_k: 8
actor_lr: 0.0005
critic_lr: 2e-3
rnd_lr: +1e-5
gamma: 0.95
tau: 0.01
action_l2: 0.5
hidden_size: 64
hidden_layers: 2
rnd_hidden_size: 32
noise_eps: 0.1
random_eps: 0
weight_bias: 0.5
weight_min: 0
weight_max: 5
evaluation_episodes: 5
evaluate_every_cycle_epochs: 1
reset_rejection: 0.05
threads: 4
checkpoint_every_epochs: 10
checkpoint_buffers: false
video_every_epochs: 2
video_episodes: 3
video_camera: default,top
video_caption: true
video_required: false
)");
  const ExperimentConfig config = load_experiment_config(path);
  EXPECT_EQ(config.name, "push_counts");
  EXPECT_EQ(config.runs_dir, "/tmp/runs");
  EXPECT_EQ(config.task, "FetchPickAndPlace");
  EXPECT_EQ(config.method, "counts");
  EXPECT_EQ(config.seed, 42u);
  EXPECT_EQ(config.workers, 2);
  EXPECT_EQ(config.rollouts_per_worker, 2);
  EXPECT_EQ(config.epochs, 100);
  EXPECT_EQ(config.cycles_per_epoch, 10);
  EXPECT_EQ(config.updates_per_cycle, 80);
  EXPECT_EQ(config.batch_size, 128);
  EXPECT_EQ(config.buffer_size, 1000000);
  EXPECT_EQ(config.buffer_overwrite, "random");
  EXPECT_EQ(config.replay_k, 8);
  EXPECT_EQ(config.actor_lr, 0.0005);
  EXPECT_EQ(config.critic_lr, 2e-3);
  EXPECT_EQ(config.rnd_lr, 1e-5);
  EXPECT_EQ(config.gamma, 0.95);
  EXPECT_EQ(config.tau, 0.01);
  EXPECT_EQ(config.action_l2, 0.5);
  EXPECT_EQ(config.hidden_size, 64);
  EXPECT_EQ(config.hidden_layers, 2);
  EXPECT_EQ(config.rnd_hidden_size, 32);
  EXPECT_EQ(config.noise_eps, 0.1);
  EXPECT_EQ(config.random_eps, 0.0);
  EXPECT_EQ(config.weight_bias, 0.5);
  EXPECT_EQ(config.weight_min, 0.0);
  EXPECT_EQ(config.weight_max, 5.0);
  EXPECT_EQ(config.evaluation_episodes, 5);
  EXPECT_EQ(config.evaluate_every_cycle_epochs, 1);
  EXPECT_EQ(config.reset_rejection, 0.05);
  EXPECT_EQ(config.threads, 4);
  EXPECT_EQ(config.checkpoint_every_epochs, 10);
  EXPECT_FALSE(config.checkpoint_buffers);
  EXPECT_EQ(config.video_every_epochs, 2);
  EXPECT_EQ(config.video_episodes, 3);
  EXPECT_EQ(config.video_camera, "default,top");
  EXPECT_TRUE(config.video_caption);
  EXPECT_FALSE(config.video_required);
  EXPECT_EQ(config.source_file, path);
}

TEST_F(ExperimentConfigTest, BaseIsAppliedFirstAndTheIncludingFileWins) {
  write("common.yaml", "seed: 1\nepochs: 5\ntask: FetchReach\n");
  // `base` after other keys: still applied first.
  const std::string path = write("top.yaml", "seed: 2\nbase: common.yaml\nworkers: 3\n");
  const ExperimentConfig config = load_experiment_config(path);
  EXPECT_EQ(config.seed, 2u);            // the including file wins
  EXPECT_EQ(config.epochs, 5);           // from the base
  EXPECT_EQ(config.task, "FetchReach");  // from the base
  EXPECT_EQ(config.workers, 3);          // only in the top file
  EXPECT_EQ(config.batch_size, 256);     // default
  EXPECT_EQ(config.source_file, path);   // the top file
}

TEST_F(ExperimentConfigTest, BasesChainRelativeToTheIncludingFile) {
  write("bases/root.yaml", "seed: 1\nepochs: 1\nworkers: 1\nmethod: mean\n");
  write("bases/object.yaml", "base: root.yaml\nseed: 2\nepochs: 2\n");  // relative to bases/
  const std::string path = write("paper/push.yaml", "base: ../bases/object.yaml\nseed: 3\n");
  const ExperimentConfig config = load_experiment_config(path, {"workers=4"});
  EXPECT_EQ(config.seed, 3u);        // top file
  EXPECT_EQ(config.epochs, 2);       // middle base
  EXPECT_EQ(config.method, "mean");  // root base
  EXPECT_EQ(config.workers, 4);      // override
}

TEST_F(ExperimentConfigTest, BaseCycleIsAnErrorNamingTheFiles) {
  const std::string a = write("a.yaml", "base: b.yaml\nseed: 1\n");
  const std::string b = write("b.yaml", "seed: 2\nbase: a.yaml\n");
  EXPECT_EQ(load_error(a), b + ":2: key 'base': cycle of bases: " + a + " -> " + b + " -> " + a);
  const std::string self = write("self.yaml", "base: ./self.yaml\n");
  EXPECT_EQ(load_error(self), self + ":1: key 'base': cycle of bases: " + self + " -> " + self);
}

TEST_F(ExperimentConfigTest, MissingBaseNamesTheIncludingLine) {
  const std::string path = write("top.yaml", "seed: 1\nbase: nowhere.yaml\n");
  EXPECT_EQ(load_error(path),
            path + ":2: key 'base': cannot open '" + path_of("nowhere.yaml") + "'");
  const std::string listed = write("listed.yaml", "base: [a.yaml]\n");
  EXPECT_EQ(load_error(listed),
            listed + ":1: key 'base': expected a string, got a sequence (a config file)");
}

TEST_F(ExperimentConfigTest, ErrorsInABaseNameTheBaseFile) {
  const std::string base = write("base.yaml", "# base\nseed: 1\nepochs: x\n");
  const std::string path = write("top.yaml", "base: base.yaml\n");
  EXPECT_EQ(load_error(path), base + ":3: key 'epochs': expected an integer, got 'x'");

  // A range error stays where the value was set last: in the base unless a later file fixes it.
  write("zero.yaml", "\nepochs: 0\n");
  const std::string zero = path_of("zero.yaml");
  EXPECT_EQ(load_error(write("uses_zero.yaml", "base: zero.yaml\n")),
            zero + ":2: key 'epochs': must be >= 1, got 0");
  EXPECT_EQ(load_experiment_config(write("fixes_zero.yaml", "base: zero.yaml\nepochs: 3\n")).epochs,
            3);
}

// ---------------------------------------------------------------------------------------------
// Errors: one line, file, 1-based line, key
// ---------------------------------------------------------------------------------------------

TEST_F(ExperimentConfigTest, UnknownKeySuggestsTheClosestKey) {
  const std::string path = write("c.yaml", "seed: 1\n\nepoch: 5\n");
  EXPECT_EQ(load_error(path), path + ":3: unknown key 'epoch' (did you mean 'epochs'?)");
  EXPECT_EQ(load_error(write("d.yaml", "bach_sise: 5\n")),
            path_of("d.yaml") + ":1: unknown key 'bach_sise' (did you mean 'batch_size'?)");
  EXPECT_EQ(load_error(write("e.yaml", "seed: 1\ncolour: red\n")),
            path_of("e.yaml") + ":2: unknown key 'colour'");
  EXPECT_EQ(load_error(write("f.yaml", "seed: 1\nsource_file: x\n")),
            path_of("f.yaml") + ":2: unknown key 'source_file'");
}

TEST_F(ExperimentConfigTest, WrongTypeNamesKeyAndValue) {
  struct Case {
    std::string line;      // the key's line (the second of the file)
    std::string expected;  // the message after "FILE:2: "
  };
  const std::vector<Case> cases = {
      {"epochs: abc", "key 'epochs': expected an integer, got 'abc'"},
      {"epochs: 2.5", "key 'epochs': expected an integer, got '2.5'"},
      {"epochs: 1e3", "key 'epochs': expected an integer, got '1e3'"},
      {"epochs: \"5\"", "key 'epochs': expected an integer, got the quoted string '5'"},
      {"epochs:", "key 'epochs': expected an integer, got null"},
      {"epochs: [1, 2]", "key 'epochs': expected an integer, got a sequence"},
      {"epochs: 99999999999",
       "key 'epochs': expected an integer in [-2147483648, 2147483647], got '99999999999'"},
      {"seed: -1", "key 'seed': expected a non-negative integer, got '-1'"},
      {"gamma: high", "key 'gamma': expected a number, got 'high'"},
      {"gamma: .inf", "key 'gamma': expected a number, got '.inf'"},
      {"gamma: inf", "key 'gamma': expected a finite number, got 'inf'"},
      {"checkpoint_buffers: yes", "key 'checkpoint_buffers': expected true or false, got 'yes'"},
      {"checkpoint_buffers: 1", "key 'checkpoint_buffers': expected true or false, got '1'"},
      {"name: {a: 1}", "key 'name': expected a string, got a map"},
      {"task: null", "key 'task': expected a string, got null"},
      {"reset_rejection: off", "key 'reset_rejection': expected a number or null, got 'off'"},
      {"video_caption: yes", "key 'video_caption': expected true or false, got 'yes'"},
      {"video_caption: \"true\"",
       "key 'video_caption': expected true or false, got the quoted string 'true'"},
      {"video_camera: [default, top]", "key 'video_camera': expected a string, got a sequence"},
  };
  for (const Case& c : cases) {
    const std::string path = write("c.yaml", "# types\n" + c.line + "\n");
    EXPECT_EQ(load_error(path), path + ":2: " + c.expected) << c.line;
  }
}

TEST_F(ExperimentConfigTest, OutOfRangeValuesNameKeyAndRange) {
  struct Case {
    std::string line;      // the key's line (the third of the file)
    std::string expected;  // the message after "FILE:3: "
  };
  const std::vector<Case> cases = {
      {"workers: 0", "key 'workers': must be >= 1, got 0"},
      {"epochs: -2", "key 'epochs': must be >= 1, got -2"},
      {"batch_size: 0", "key 'batch_size': must be >= 1, got 0"},
      {"threads: 0", "key 'threads': must be >= 1, got 0"},
      {"updates_per_cycle: -1", "key 'updates_per_cycle': must be >= 0, got -1"},
      {"evaluation_episodes: -1", "key 'evaluation_episodes': must be >= 0, got -1"},
      {"actor_lr: 0", "key 'actor_lr': must be > 0, got 0"},
      {"rnd_lr: -1e-4", "key 'rnd_lr': must be > 0, got -0.0001"},
      {"actor_lr: 1e-50", "key 'actor_lr': must be > 0, got 1e-50 (0 as a float)"},
      {"critic_lr: 1e300", "key 'critic_lr': must fit a float, got 1e+300"},
      {"gamma: 1", "key 'gamma': must be in (0, 1), got 1"},
      {"gamma: 0", "key 'gamma': must be in (0, 1), got 0"},
      {"tau: 0", "key 'tau': must be in (0, 1], got 0"},
      {"tau: 1.5", "key 'tau': must be in (0, 1], got 1.5"},
      {"noise_eps: 1.5", "key 'noise_eps': must be in [0, 1], got 1.5"},
      {"random_eps: -0.1", "key 'random_eps': must be in [0, 1], got -0.1"},
      {"action_l2: -1", "key 'action_l2': must be >= 0, got -1"},
      {"buffer_size: 49",
       "key 'buffer_size': must hold at least one episode (50 transitions of FetchPush), got 49"},
      {"buffer_overwrite: lifo",
       "key 'buffer_overwrite': unknown buffer_overwrite 'lifo' (known: fifo, random)"},
      {"weight_max: 0.5", "key 'weight_max': must be >= weight_min (1), got 0.5"},
      {"weight_min: 4", "key 'weight_min': must be <= weight_max (3), got 4"},
      {"reset_rejection: -0.1", "key 'reset_rejection': must be >= 0 or null, got -0.1"},
      {"name: a/b", "key 'name': must be a folder name (not empty, no '/'), got 'a/b'"},
      {"runs_dir: ''", "key 'runs_dir': must not be empty"},
      {"checkpoint_every_epochs: 0", "key 'checkpoint_every_epochs': must be >= 1, got 0"},
      {"video_camera: moon",
       "key 'video_camera': unknown camera 'moon' (known: default, front, side, top)"},
      {"video_camera: default,moon",
       "key 'video_camera': unknown camera 'moon' (known: default, front, side, top)"},
      {"video_camera: top, default, top", "key 'video_camera': camera 'top' listed twice"},
      {"video_camera: default,", "key 'video_camera': empty camera name in 'default,'"},
      {"video_camera: ''", "key 'video_camera': names no camera"},
  };
  for (const Case& c : cases) {
    const std::string path = write("c.yaml", "# ranges\nseed: 1\n" + c.line + "\n");
    EXPECT_EQ(load_error(path), path + ":3: " + c.expected) << c.line;
  }
}

TEST_F(ExperimentConfigTest, CrossKeyErrorNamesTheKeySetLast) {
  // weight_min set on line 2, weight_max on line 3: the later one is reported.
  const std::string path = write("w.yaml", "\nweight_min: 2\nweight_max: 1.5\n");
  EXPECT_EQ(load_error(path), path + ":3: key 'weight_max': must be >= weight_min (2), got 1.5");
  // An override that breaks the pair is named.
  EXPECT_EQ(load_error(write("ok.yaml", "weight_min: 2\n"), {"weight_max=1"}),
            "override 'weight_max=1': key 'weight_max': must be >= weight_min (2), got 1");
  // Both in one order of overrides is fine: the check runs after all of them.
  const ExperimentConfig config =
      load_experiment_config(write("n.yaml", ""), {"weight_min=5", "weight_max=6"});
  EXPECT_EQ(config.weight_min, 5.0);
  EXPECT_EQ(config.weight_max, 6.0);
}

TEST_F(ExperimentConfigTest, BadMethodListsTheMethods) {
  const std::string path = write("m.yaml", "task: FetchPush\nmethod: nrs\n");
  EXPECT_EQ(load_error(path),
            path +
                ":2: key 'method': unknown method 'nrs' (known: none, nsr, nsr_zscore, mean, "
                "random, random_scalar, counts)");
}

TEST_F(ExperimentConfigTest, BadTaskListsTheTasks) {
  const std::string path = write("t.yaml", "task: FetchPick\n");
  EXPECT_EQ(load_error(path),
            path +
                ":1: key 'task': unknown task 'FetchPick' (known: FetchReach, FetchReachDense, "
                "FetchPush, FetchPushDense, FetchPickAndPlace, FetchPickAndPlaceDense, "
                "FetchSlide, FetchSlideDense)");
}

TEST_F(ExperimentConfigTest, MalformedYamlNamesFileAndLine) {
  // yaml-cpp's message, at the (1-based) line where yaml-cpp found the problem.
  const std::string flow = write("flow.yaml", "seed: 1\nepochs: [1, 2\nworkers: 2\n");
  EXPECT_EQ(load_error(flow), flow + ":3: end of sequence flow not found");
  const std::string indent = write("indent.yaml", "seed: 1\nepochs: 2\n  workers: 2\n");
  EXPECT_EQ(load_error(indent), indent + ":3: illegal map value");
  const std::string trailing = write("trailing.yaml", "seed: 1\nname: 'a' b\n");
  EXPECT_EQ(load_error(trailing), trailing + ":2: end of map not found");
  const std::string tab = write("tab.yaml", "seed: 1\n\tepochs: 2\n");
  EXPECT_EQ(load_error(tab), tab + ":2: illegal tab when looking for indentation");
  const std::string escape = write("escape.yaml", "\nname: \"x\\q\"\n");
  EXPECT_EQ(load_error(escape), escape + ":2: unknown escape character: q");
}

TEST_F(ExperimentConfigTest, TopLevelMustBeAMapOfKeys) {
  const std::string list = write("list.yaml", "# a list\n- seed: 1\n");
  EXPECT_EQ(load_error(list), list + ":2: the top level must be a map of keys, got a sequence");
  const std::string scalar = write("scalar.yaml", "hello\n");
  EXPECT_EQ(load_error(scalar), scalar + ":1: the top level must be a map of keys, got 'hello'");
  const std::string twice = write("twice.yaml", "seed: 1\nepochs: 2\nseed: 3\n");
  EXPECT_EQ(load_error(twice), twice + ":3: key 'seed': set twice (also on line 1)");
  const std::string documents = write("documents.yaml", "seed: 1\n---\nseed: 2\n");
  EXPECT_EQ(load_error(documents),
            documents + ":3: more than one YAML document (a config is one map of keys)");
}

TEST_F(ExperimentConfigTest, MissingFileCannotOpen) {
  const std::string path = path_of("missing.yaml");
  EXPECT_EQ(load_error(path), path + ": cannot open");
  EXPECT_EQ(load_error(folder_.string()), folder_.string() + ": cannot open");
}

// Found by fuzzing (fuzz/experiment_config_fuzzer.cpp, docs/reliability.md "Fuzzing"): text on
// which yaml-cpp 0.7's LoadAll never returns, a base that is a device (read without end), and
// control characters quoted in a message.
TEST_F(ExperimentConfigTest, FuzzFindingsAreOneLineErrors) {
  const std::string comma = write("comma.yaml", ",");
  EXPECT_EQ(load_error(comma), comma + ":1: malformed YAML (no document can be read)");
  const std::string device = write("device.yaml", "base: /dev/zero\n");
  EXPECT_EQ(load_error(device),
            device + ":1: key 'base': cannot open '/dev/zero' (not a regular file)");
  const std::string message = error_of([] {
    ExperimentConfig config;
    apply_override(config, "se\ted=1\n");
  });
  EXPECT_EQ(message.find_first_of("\n\r\t"), std::string::npos) << message;
  EXPECT_NE(message.find("'se\\ted'"), std::string::npos) << message;
}

// ---------------------------------------------------------------------------------------------
// Overrides
// ---------------------------------------------------------------------------------------------

TEST_F(ExperimentConfigTest, OverridesApplyInOrderAfterTheFiles) {
  write("base.yaml", "seed: 1\nmethod: mean\n");
  const std::string path = write("top.yaml", "base: base.yaml\nseed: 2\nepochs: 4\n");
  const ExperimentConfig config =
      load_experiment_config(path, {"seed=3", "method=none", "seed=4", "name=run two",
                                    "actor_lr=5e-4", "threads=+2", "checkpoint_buffers=false"});
  EXPECT_EQ(config.seed, 4u);  // the last override wins over the files and earlier overrides
  EXPECT_EQ(config.method, "none");
  EXPECT_EQ(config.epochs, 4);  // file value kept
  EXPECT_EQ(config.name, "run two");
  EXPECT_EQ(config.actor_lr, 5e-4);
  EXPECT_EQ(config.threads, 2);
  EXPECT_FALSE(config.checkpoint_buffers);
}

TEST_F(ExperimentConfigTest, BadOverridesNameTheOverride) {
  const std::string path = write("ok.yaml", "seed: 1\n");
  EXPECT_EQ(load_error(path, {"seed=2", "epochs"}), "override 'epochs': expected key=value");
  EXPECT_EQ(load_error(path, {"=3"}), "override '=3': expected key=value (no key before '=')");
  EXPECT_EQ(load_error(path, {"epoch=3"}),
            "override 'epoch=3': unknown key 'epoch' (did you mean 'epochs'?)");
  EXPECT_EQ(load_error(path, {"flavour=3"}), "override 'flavour=3': unknown key 'flavour'");
  EXPECT_EQ(load_error(path, {"epochs=abc"}),
            "override 'epochs=abc': key 'epochs': expected an integer, got 'abc'");
  EXPECT_EQ(load_error(path, {"epochs=2.5"}),
            "override 'epochs=2.5': key 'epochs': expected an integer, got '2.5'");
  EXPECT_EQ(load_error(path, {"epochs=0"}),
            "override 'epochs=0': key 'epochs': must be >= 1, got 0");
  EXPECT_EQ(load_error(path, {"gamma=1"}),
            "override 'gamma=1': key 'gamma': must be in (0, 1), got 1");
  EXPECT_EQ(load_error(path, {"method=nrs"}),
            "override 'method=nrs': key 'method': unknown method 'nrs' (known: none, nsr, "
            "nsr_zscore, mean, random, random_scalar, counts)");
  EXPECT_EQ(load_error(path, {"base=other.yaml"}),
            "override 'base=other.yaml': key 'base': can only be set in a config file");
  const std::string malformed = load_error(path, {"name=[a"});
  EXPECT_TRUE(malformed.starts_with("override 'name=[a': key 'name': ")) << malformed;
  // A range error of an override that a later override fixes is no error.
  EXPECT_EQ(load_experiment_config(path, {"epochs=0", "epochs=2"}).epochs, 2);
}

TEST_F(ExperimentConfigTest, ApplyOverrideChecksTheKeyAndKeepsTheConfigOnError) {
  ExperimentConfig config;
  apply_override(config, "workers=2");
  EXPECT_EQ(config.workers, 2);
  const ExperimentConfig before = config;
  EXPECT_EQ(error_of([&] { apply_override(config, "workers=0"); }),
            "override 'workers=0': key 'workers': must be >= 1, got 0");
  EXPECT_EQ(config, before);
  // Checks across keys are validate's: weight_min above weight_max until weight_max follows.
  apply_override(config, "weight_min=5");
  EXPECT_EQ(error_of([&] { validate(config, "cli"); }),
            "cli: key 'weight_max': must be >= weight_min (5), got 3");
  apply_override(config, "weight_max=7");
  EXPECT_NO_THROW(validate(config, "cli"));
}

TEST_F(ExperimentConfigTest, ValidateNamesWhere) {
  ExperimentConfig config;
  config.tau = 2.0;
  EXPECT_EQ(error_of([&] { validate(config, "run.yaml"); }),
            "run.yaml: key 'tau': must be in (0, 1], got 2");
  EXPECT_EQ(error_of([&] { validate(config, ""); }), "key 'tau': must be in (0, 1], got 2");
  config.tau = 0.5;
  config.task = "FetchFly";
  EXPECT_TRUE(error_of([&] { validate(config, "x"); }).starts_with("x: key 'task': unknown task"));
}

// ---------------------------------------------------------------------------------------------
// reset_rejection
// ---------------------------------------------------------------------------------------------

TEST_F(ExperimentConfigTest, ResetRejectionNullDisablesIt) {
  for (const char* value : {"null", "~", "", "none", "Null"}) {
    const std::string path = write("r.yaml", std::string("reset_rejection: ") + value + "\n");
    const ExperimentConfig config = load_experiment_config(path);
    EXPECT_FALSE(config.reset_rejection.has_value()) << value;
    EXPECT_FALSE(to_trainer_settings(config).reset_rejection_threshold.has_value()) << value;
  }
  const std::string path = write("r.yaml", "reset_rejection: 0.05\n");
  EXPECT_EQ(load_experiment_config(path).reset_rejection, 0.05);
  EXPECT_FALSE(load_experiment_config(path, {"reset_rejection=null"}).reset_rejection);
  EXPECT_FALSE(load_experiment_config(path, {"reset_rejection=none"}).reset_rejection);
  EXPECT_FALSE(load_experiment_config(path, {"reset_rejection="}).reset_rejection);
  EXPECT_EQ(
      load_experiment_config(path, {"reset_rejection=none", "reset_rejection=0.1"}).reset_rejection,
      0.1);
}

// ---------------------------------------------------------------------------------------------
// Videos
// ---------------------------------------------------------------------------------------------

TEST_F(ExperimentConfigTest, VideoCaptionAndCameraLists) {
  const ExperimentConfig defaults;
  EXPECT_FALSE(defaults.video_caption);
  EXPECT_EQ(defaults.video_camera, "default");
  const std::string path = write("v.yaml", "video_every_epochs: 1\nvideo_camera: top, default\n");
  const ExperimentConfig config =
      load_experiment_config(path, {"video_caption=true", "video_camera=side,front"});
  EXPECT_TRUE(config.video_caption);
  EXPECT_EQ(config.video_camera, "side,front");
  EXPECT_EQ(load_experiment_config(path).video_camera, "top, default");
  // Bad lists in overrides name the override.
  EXPECT_EQ(load_error(path, {"video_camera=default,default"}),
            "override 'video_camera=default,default': key 'video_camera': camera 'default' "
            "listed twice");
  EXPECT_EQ(load_error(path, {"video_caption=1"}),
            "override 'video_caption=1': key 'video_caption': expected true or false, got '1'");
  // A list written back reads back the same.
  ExperimentConfig listed = config;
  const std::string resolved = write("resolved.yaml", to_yaml(listed));
  listed.source_file = resolved;
  EXPECT_EQ(load_experiment_config(resolved), listed);
  EXPECT_NE(to_yaml(listed).find("\nvideo_camera: \"side,front\"\nvideo_caption: true\n"),
            std::string::npos)
      << to_yaml(listed);
}

// ---------------------------------------------------------------------------------------------
// to_yaml
// ---------------------------------------------------------------------------------------------

TEST_F(ExperimentConfigTest, ToYamlRoundTripsEveryField) {
  for (ExperimentConfig config : {ExperimentConfig{}, unusual_config()}) {
    const std::string path = write("resolved.yaml", to_yaml(config));
    config.source_file = path;
    EXPECT_EQ(load_experiment_config(path), config) << to_yaml(config);
  }
  // reset_rejection none, strings that need quotes, doubles without a short decimal form.
  ExperimentConfig config = unusual_config();
  config.reset_rejection.reset();
  config.name = "tab\there, 'single', caf\xc3\xa9 \x01";
  config.runs_dir = "back\\slash";
  config.weight_bias = 0.1 + 0.2;
  config.gamma = 0.98f;  // the float nearest 0.98, as a double
  const std::string path = write("resolved.yaml", to_yaml(config));
  config.source_file = path;
  EXPECT_EQ(load_experiment_config(path), config) << to_yaml(config);
  for (const char* word :
       {"true", "no", "~", "3", "1e5", ".5", "", " x", "a: b", "#c", "[x]", "- dash", "x\n"}) {
    config.runs_dir = word;
    if (config.runs_dir.empty()) continue;  // not a valid runs_dir
    const std::string again = write("resolved.yaml", to_yaml(config));
    config.source_file = again;
    EXPECT_EQ(load_experiment_config(again).runs_dir, word) << to_yaml(config);
  }
}

TEST_F(ExperimentConfigTest, ToYamlWritesReadableValues) {
  ExperimentConfig config;
  config.source_file = "experiments/paper/push_nsr.yaml";
  const std::string yaml = to_yaml(config);
  EXPECT_TRUE(yaml.starts_with("# ")) << yaml;
  for (const char* line :
       {"\nname: experiment\n", "\ntask: FetchPush\n", "\nseed: 0\n", "\nbuffer_size: 700000\n",
        "\nactor_lr: 0.001\n", "\nrnd_lr: 0.0001\n", "\naction_l2: 1.0\n", "\ngamma: 0.98\n",
        "\nweight_min: 1.0\n", "\nreset_rejection: 0.02\n", "\ncheckpoint_buffers: true\n"})
    EXPECT_NE(yaml.find(line), std::string::npos) << line << yaml;
  config.reset_rejection.reset();
  EXPECT_NE(to_yaml(config).find("\nreset_rejection: null\n"), std::string::npos);
  EXPECT_EQ(to_yaml(config).find("\nbase:"), std::string::npos);
}

// ---------------------------------------------------------------------------------------------
// to_trainer_settings
// ---------------------------------------------------------------------------------------------

TEST_F(ExperimentConfigTest, ToTrainerSettingsMapsEveryGroup) {
  const ExperimentConfig config = unusual_config();
  const rl::TrainerSettings settings = to_trainer_settings(config);
  // The loop.
  EXPECT_EQ(settings.workers, 3);
  EXPECT_EQ(settings.rollouts_per_worker, 2);
  EXPECT_EQ(settings.epochs, 7);
  EXPECT_EQ(settings.cycles_per_epoch, 11);
  EXPECT_EQ(settings.updates_per_cycle, 0);
  EXPECT_EQ(settings.batch_size, 33);
  // Replay and HER.
  EXPECT_EQ(settings.buffer_transitions, 12345);
  EXPECT_EQ(settings.overwrite, rl::OverwritePolicy::kRandomOverwrite);
  EXPECT_EQ(settings.replay_k, 0);
  // Exploration.
  EXPECT_EQ(settings.noise_eps, 0.0);
  EXPECT_EQ(settings.random_eps, 1.0);
  // Evaluation.
  EXPECT_EQ(settings.evaluation_episodes_per_worker, 0);
  EXPECT_EQ(settings.evaluate_every_cycle_epochs, 4);
  EXPECT_EQ(settings.reset_rejection_threshold, 2.0 / 3.0);
  // NSR.
  EXPECT_EQ(settings.weighting, rl::WeightingMode::kRandomScalar);
  EXPECT_EQ(settings.weighting_parameters.bias, -0.25f);
  EXPECT_EQ(settings.weighting_parameters.min, 0.5f);
  EXPECT_EQ(settings.weighting_parameters.max, float(123456.789));
  EXPECT_EQ(settings.weighting_parameters.std_epsilon, rl::WeightingParameters{}.std_epsilon);
  EXPECT_EQ(settings.rnd.hidden_size, 5);
  EXPECT_EQ(settings.rnd.learning_rate, 1e-7f);
  // Networks.
  EXPECT_EQ(settings.ddpg.hidden_size, 17);
  EXPECT_EQ(settings.ddpg.hidden_layers, 1);
  EXPECT_EQ(settings.ddpg.actor_learning_rate, 0.1f);
  EXPECT_EQ(settings.ddpg.critic_learning_rate, float(1.0 / 3.0));
  EXPECT_EQ(settings.ddpg.gamma, 0.999f);
  EXPECT_EQ(settings.ddpg.tau, 1.0f);
  EXPECT_EQ(settings.ddpg.action_l2, 0.0f);
  // Randomness and threads.
  EXPECT_EQ(settings.seed, 18446744073709551615ull);
  EXPECT_EQ(settings.threads, 16);

  // Every method name maps onto its mode; fifo onto kFifo.
  ExperimentConfig other;
  for (const rl::WeightingMode mode : rl::kWeightingModes) {
    other.method = std::string(rl::weighting_mode_name(mode));
    EXPECT_EQ(to_trainer_settings(other).weighting, mode) << other.method;
  }
  EXPECT_EQ(to_trainer_settings(other).overwrite, rl::OverwritePolicy::kFifo);
  EXPECT_EQ(to_trainer_settings(ExperimentConfig{}).reset_rejection_threshold, 0.02);
}

TEST_F(ExperimentConfigTest, ToTrainerSettingsDefaultsEqualTheReference) {
  const rl::TrainerSettings mapped = to_trainer_settings(ExperimentConfig{});
  const rl::TrainerSettings reference = rl::nsr_reference_settings("FetchPush");
  EXPECT_EQ(mapped.workers, reference.workers);
  EXPECT_EQ(mapped.buffer_transitions, reference.buffer_transitions);
  EXPECT_EQ(mapped.weighting, reference.weighting);
  EXPECT_EQ(mapped.ddpg.gamma, reference.ddpg.gamma);
  EXPECT_EQ(mapped.ddpg.actor_learning_rate, reference.ddpg.actor_learning_rate);
  EXPECT_EQ(mapped.rnd.learning_rate, reference.rnd.learning_rate);
  EXPECT_EQ(mapped.weighting_parameters.max, reference.weighting_parameters.max);
  EXPECT_EQ(mapped.reset_rejection_threshold, reference.reset_rejection_threshold);
  EXPECT_EQ(mapped.evaluate_every_cycle_epochs, reference.evaluate_every_cycle_epochs);
}

TEST_F(ExperimentConfigTest, ToTrainerSettingsRejectsAnInvalidConfig) {
  ExperimentConfig config;
  config.source_file = "bad.yaml";
  config.method = "nope";
  EXPECT_TRUE(error_of([&] {
                to_trainer_settings(config);
              }).starts_with("bad.yaml: key 'method': unknown method 'nope'"));
}

}  // namespace
}  // namespace nsr::experiments
