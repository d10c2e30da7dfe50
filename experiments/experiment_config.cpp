// YAML experiment configs: loading with bases and overrides, checking, writing back, and the
// learner's settings (see experiment_config.h).

#include "experiments/experiment_config.h"

#include <yaml-cpp/eventhandler.h>
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <array>
#include <charconv>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <functional>
#include <limits>
#include <map>
#include <sstream>
#include <string_view>
#include <system_error>
#include <type_traits>
#include <utility>

#include "experiments/video_cameras.h"
#include "rl/episode_buffer.h"
#include "rl/sample_weighting.h"
#include "sim/fetch_task.h"

namespace nsr::experiments {
namespace {

// ---------------------------------------------------------------------------------------------
// Numbers as text
// ---------------------------------------------------------------------------------------------

// The shortest text (fixed or scientific) that reads back as exactly `value`; fixed unless
// that is more than two characters longer ("0.001", "0.0001", "700000", "1e-07", "1e+300").
std::string number_text(double value) {
  std::array<char, 400> fixed{};
  std::array<char, 64> scientific{};
  const auto fixed_end =
      std::to_chars(fixed.data(), fixed.data() + fixed.size(), value, std::chars_format::fixed);
  const auto scientific_end =
      std::to_chars(scientific.data(), scientific.data() + scientific.size(), value,
                    std::chars_format::scientific);
  const std::size_t fixed_size = fixed_end.ptr - fixed.data();
  const std::size_t scientific_size = scientific_end.ptr - scientific.data();
  if (fixed_end.ec == std::errc{} && fixed_size <= scientific_size + 2)
    return std::string(fixed.data(), fixed_size);
  return std::string(scientific.data(), scientific_size);
}

// `value` as a YAML float that reads back exactly, with a '.' so that every YAML reader takes
// it for a real number: "1.0", "0.98", "0.0001", "1.0e-07".
std::string yaml_number_text(double value) {
  std::string text = number_text(value);
  if (text.find_first_of("ni") != std::string::npos) return text;  // not finite: not written
  const std::size_t exponent = text.find('e');
  const std::size_t mantissa_end = exponent == std::string::npos ? text.size() : exponent;
  if (text.substr(0, mantissa_end).find('.') == std::string::npos) text.insert(mantissa_end, ".0");
  return text;
}

// An integer as text.
template <typename Int>
std::string integer_text(Int value) {
  return std::to_string(value);
}

// ---------------------------------------------------------------------------------------------
// Reading values from YAML nodes
// ---------------------------------------------------------------------------------------------

// A value that does not fit its key: what is wrong (the caller adds where and which key).
struct ValueError {
  std::string what;
};

// Whether `node` is a scalar written without quotes (yaml-cpp tags quoted scalars "!").
bool is_plain_scalar(const YAML::Node& node) { return node.IsScalar() && node.Tag() != "!"; }

// How a node reads in a message: 'text' for a plain scalar, "the quoted string 'text'", "null",
// "a sequence" or "a map".
std::string describe(const YAML::Node& node) {
  if (!node.IsDefined() || node.IsNull()) return "null";
  if (node.IsSequence()) return "a sequence";
  if (node.IsMap()) return "a map";
  if (!is_plain_scalar(node)) return "the quoted string '" + node.Scalar() + "'";
  return "'" + node.Scalar() + "'";
}

// Throws "expected <kind>, got <node>".
[[noreturn]] void throw_expected(const std::string& kind, const YAML::Node& node) {
  throw ValueError{"expected " + kind + ", got " + describe(node)};
}

// A plain decimal integer ("42", "-3", "+7"); nothing else (not 2.5, not "1e6", not quoted).
template <typename Int>
Int read_integer(const YAML::Node& node) {
  const std::string kind = std::is_signed_v<Int> ? "an integer" : "a non-negative integer";
  if (!is_plain_scalar(node)) throw_expected(kind, node);
  const std::string& text = node.Scalar();
  std::string_view digits = text;
  if (digits.starts_with('+')) digits.remove_prefix(1);  // from_chars takes no '+'
  if (digits.empty() || (digits.size() < text.size() && digits.front() == '-'))
    throw_expected(kind, node);
  Int value{};
  const auto [end, error] = std::from_chars(digits.data(), digits.data() + digits.size(), value);
  if (error == std::errc::result_out_of_range && end == digits.data() + digits.size())
    throw ValueError{"expected an integer in [" + integer_text(std::numeric_limits<Int>::min()) +
                     ", " + integer_text(std::numeric_limits<Int>::max()) + "], got '" + text +
                     "'"};
  if (error != std::errc{} || end != digits.data() + digits.size()) throw_expected(kind, node);
  return value;
}

// A plain finite number ("0.98", "1e-3", "3", "+0.5"); not quoted, not .inf or .nan.
double read_number(const YAML::Node& node) {
  if (!is_plain_scalar(node)) throw_expected("a number", node);
  const std::string& text = node.Scalar();
  std::string_view digits = text;
  if (digits.starts_with('+')) digits.remove_prefix(1);  // from_chars takes no '+'
  if (digits.empty() || (digits.size() < text.size() && digits.front() == '-'))
    throw_expected("a number", node);
  double value = 0.0;
  const auto [end, error] = std::from_chars(digits.data(), digits.data() + digits.size(), value);
  if (end != digits.data() + digits.size() ||
      (error != std::errc{} && error != std::errc::result_out_of_range))
    throw_expected("a number", node);
  if (error == std::errc::result_out_of_range || !std::isfinite(value))
    throw ValueError{"expected a finite number, got '" + text + "'"};
  return value;
}

// true or false (also True/TRUE, False/FALSE, as YAML 1.2 has them; not yes/no/on/off).
bool read_boolean(const YAML::Node& node) {
  if (is_plain_scalar(node)) {
    const std::string& text = node.Scalar();
    if (text == "true" || text == "True" || text == "TRUE") return true;
    if (text == "false" || text == "False" || text == "FALSE") return false;
  }
  throw_expected("true or false", node);
}

// Any scalar, quoted or not, as its text; not null, not a sequence or a map.
std::string read_string(const YAML::Node& node) {
  if (!node.IsScalar()) throw_expected("a string", node);
  return node.Scalar();
}

// A number, or none for null (`key: null`, `key: ~`, `key:`) and for the plain word `none`.
std::optional<double> read_optional_number(const YAML::Node& node) {
  if (!node.IsDefined() || node.IsNull()) return std::nullopt;
  if (is_plain_scalar(node) && node.Scalar() == "none") return std::nullopt;
  if (!is_plain_scalar(node)) throw_expected("a number or null", node);
  try {
    return read_number(node);
  } catch (const ValueError& error) {
    if (error.what.starts_with("expected a number,")) throw_expected("a number or null", node);
    throw;
  }
}

// ---------------------------------------------------------------------------------------------
// Writing strings as YAML
// ---------------------------------------------------------------------------------------------

// Whether `text` reads back as the same string when written without quotes: only
// [A-Za-z0-9_./-], starting with a letter, '_' or '/', and not a YAML null or boolean word.
bool is_safe_plain(const std::string& text) {
  if (text.empty()) return false;
  const auto allowed = [](char c) {
    return std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '.' || c == '/' ||
           c == '-';
  };
  if (!std::all_of(text.begin(), text.end(), allowed)) return false;
  const char first = text.front();
  if (!(std::isalpha(static_cast<unsigned char>(first)) || first == '_' || first == '/'))
    return false;
  std::string lower = text;
  std::transform(lower.begin(), lower.end(), lower.begin(),
                 [](unsigned char c) { return char(std::tolower(c)); });
  for (const char* word : {"null", "true", "false", "yes", "no", "on", "off", "y", "n", "none"})
    if (lower == word) return false;
  return true;
}

// `text` as a YAML scalar: plain when that is safe, otherwise double-quoted with escapes.
std::string yaml_string(const std::string& text) {
  if (is_safe_plain(text)) return text;
  std::string quoted = "\"";
  for (const char c : text) {
    const auto byte = static_cast<unsigned char>(c);
    if (c == '"' || c == '\\') {
      quoted += '\\';
      quoted += c;
    } else if (c == '\n') {
      quoted += "\\n";
    } else if (c == '\t') {
      quoted += "\\t";
    } else if (byte < 0x20 || byte == 0x7f) {
      static constexpr char kHex[] = "0123456789abcdef";
      quoted += "\\x";
      quoted += kHex[byte >> 4];
      quoted += kHex[byte & 0xf];
    } else {
      quoted += c;  // printable ASCII and UTF-8 bytes as they are
    }
  }
  return quoted + "\"";
}

// ---------------------------------------------------------------------------------------------
// Ranges
// ---------------------------------------------------------------------------------------------

// An interval of allowed real values; an unset end is unbounded.
struct Interval {
  std::optional<double> low;   // lower end
  bool low_inclusive = true;   // [low or (low
  std::optional<double> high;  // upper end
  bool high_inclusive = true;  // high] or high)

  // Whether `value` lies in the interval.
  bool contains(double value) const {
    if (low && (low_inclusive ? value < *low : value <= *low)) return false;
    if (high && (high_inclusive ? value > *high : value >= *high)) return false;
    return true;
  }
  // "in (0, 1]", "> 0", ">= 0", "<= 1" (empty when unbounded).
  std::string text() const {
    if (low && high)
      return std::string("in ") + (low_inclusive ? "[" : "(") + number_text(*low) + ", " +
             number_text(*high) + (high_inclusive ? "]" : ")");
    if (low) return (low_inclusive ? ">= " : "> ") + number_text(*low);
    if (high) return (high_inclusive ? "<= " : "< ") + number_text(*high);
    return {};
  }
};

// (0, inf): learning rates.
Interval positive() { return Interval{0.0, false, std::nullopt, true}; }
// [0, inf).
Interval non_negative() { return Interval{0.0, true, std::nullopt, true}; }
// [0, 1]: probabilities and noise scales.
Interval unit_closed() { return Interval{0.0, true, 1.0, true}; }
// (0, 1): the discount.
Interval unit_open() { return Interval{0.0, false, 1.0, false}; }
// (0, 1]: the target update rate.
Interval unit_open_closed() { return Interval{0.0, false, 1.0, true}; }
// Anything finite.
Interval any_number() { return Interval{}; }

// The transitions of one episode of `task` (50 for every Fetch task).
int episode_transitions(const std::string& task) {
  return sim::FetchTaskConfig::from_id(task).max_episode_steps;
}

// The largest buffer an rl::EpisodeBuffer takes: 2^30 episodes.
std::int64_t max_buffer_transitions(const std::string& task) {
  return (std::int64_t(1) << 30) * episode_transitions(task);
}

// "a, b, c".
std::string joined(const std::vector<std::string>& names) {
  std::string text;
  for (const std::string& name : names) text += (text.empty() ? "" : ", ") + name;
  return text;
}

// The config names of the weighting modes, in declaration order.
std::vector<std::string> method_names() {
  std::vector<std::string> names;
  for (const rl::WeightingMode mode : rl::kWeightingModes)
    names.emplace_back(rl::weighting_mode_name(mode));
  return names;
}

// The buffer_overwrite names.
const std::vector<std::string>& overwrite_names() {
  static const std::vector<std::string> names = {"fifo", "random"};
  return names;
}

// ---------------------------------------------------------------------------------------------
// The keys
// ---------------------------------------------------------------------------------------------

// What a key's own range check says: nothing when the value is fine, else what is wrong.
using CheckResult = std::optional<std::string>;

// One config key: how to read it into a config, write it as YAML, and check its own range
// (checks that involve two keys are in check_config).
struct KeySpec {
  std::string name;                                                // the key
  std::function<void(ExperimentConfig&, const YAML::Node&)> read;  // throws ValueError
  std::function<std::string(const ExperimentConfig&)> write;       // the YAML value
  std::function<CheckResult(const ExperimentConfig&)> check;       // the key's own range
};

// An integer key whose values must lie in [min, max].
template <typename Int>
KeySpec integer_key(std::string name, Int ExperimentConfig::*field, Int min,
                    Int max = std::numeric_limits<Int>::max()) {
  KeySpec spec;
  spec.name = std::move(name);
  spec.read = [field](ExperimentConfig& config, const YAML::Node& node) {
    config.*field = read_integer<Int>(node);
  };
  spec.write = [field](const ExperimentConfig& config) { return integer_text(config.*field); };
  spec.check = [field, min, max](const ExperimentConfig& config) -> CheckResult {
    const Int value = config.*field;
    if (value >= min && value <= max) return std::nullopt;
    const std::string range = max == std::numeric_limits<Int>::max()
                                  ? ">= " + integer_text(min)
                                  : "in [" + integer_text(min) + ", " + integer_text(max) + "]";
    return "must be " + range + ", got " + integer_text(value);
  };
  return spec;
}

// A real key whose values must lie in `interval`. `as_float`: the learner keeps it as a float,
// so the float value is checked (it must also be finite as a float).
KeySpec number_key(std::string name, double ExperimentConfig::*field, Interval interval,
                   bool as_float) {
  KeySpec spec;
  spec.name = std::move(name);
  spec.read = [field](ExperimentConfig& config, const YAML::Node& node) {
    config.*field = read_number(node);
  };
  spec.write = [field](const ExperimentConfig& config) { return yaml_number_text(config.*field); };
  spec.check = [field, interval, as_float](const ExperimentConfig& config) -> CheckResult {
    const double value = config.*field;
    const double used = as_float ? double(float(value)) : value;
    if (!std::isfinite(used))
      return std::string(as_float ? "must fit a float" : "must be finite") + ", got " +
             number_text(value);
    if (interval.contains(used)) return std::nullopt;
    std::string what = "must be " + interval.text() + ", got " + number_text(value);
    if (used != value && interval.contains(value))
      what += " (" + number_text(used) + " as a float)";
    return what;
  };
  return spec;
}

// A string key; `check` tells what is wrong with a value (or nothing).
KeySpec string_key(std::string name, std::string ExperimentConfig::*field,
                   std::function<CheckResult(const std::string&)> check) {
  KeySpec spec;
  spec.name = std::move(name);
  spec.read = [field](ExperimentConfig& config, const YAML::Node& node) {
    config.*field = read_string(node);
  };
  spec.write = [field](const ExperimentConfig& config) { return yaml_string(config.*field); };
  spec.check = [field, check = std::move(check)](const ExperimentConfig& config) {
    return check(config.*field);
  };
  return spec;
}

// A string key whose value must be one of `names` (`what` names the kind, e.g. "method").
KeySpec choice_key(std::string name, std::string ExperimentConfig::*field, std::string what,
                   std::function<std::vector<std::string>()> names) {
  return string_key(
      std::move(name), field,
      [what = std::move(what), names = std::move(names)](const std::string& value) -> CheckResult {
        const std::vector<std::string> known = names();
        if (std::find(known.begin(), known.end(), value) != known.end()) return std::nullopt;
        return "unknown " + what + " '" + value + "' (known: " + joined(known) + ")";
      });
}

// A boolean key.
KeySpec boolean_key(std::string name, bool ExperimentConfig::*field) {
  KeySpec spec;
  spec.name = std::move(name);
  spec.read = [field](ExperimentConfig& config, const YAML::Node& node) {
    config.*field = read_boolean(node);
  };
  spec.write = [field](const ExperimentConfig& config) {
    return std::string(config.*field ? "true" : "false");
  };
  spec.check = [](const ExperimentConfig&) -> CheckResult { return std::nullopt; };
  return spec;
}

// Every key, in the order of the header (and of to_yaml).
const std::vector<KeySpec>& key_specs() {
  static const std::vector<KeySpec> specs = [] {
    using C = ExperimentConfig;
    std::vector<KeySpec> keys;
    // ---------------------------------------------------------------- what and where
    keys.push_back(string_key("name", &C::name, [](const std::string& value) -> CheckResult {
      if (value.empty() || value == "." || value == ".." ||
          value.find_first_of("/\\") != std::string::npos)
        return "must be a folder name (not empty, no '/'), got '" + value + "'";
      return std::nullopt;
    }));
    keys.push_back(
        string_key("runs_dir", &C::runs_dir, [](const std::string& value) -> CheckResult {
          if (value.empty()) return std::string("must not be empty");
          return std::nullopt;
        }));
    keys.push_back(choice_key("task", &C::task, "task", &sim::FetchTaskConfig::ids));
    keys.push_back(choice_key("method", &C::method, "method", &method_names));
    keys.push_back(string_key("label", &C::label,
                              [](const std::string&) -> CheckResult { return std::nullopt; }));
    keys.push_back(integer_key<std::uint64_t>("seed", &C::seed, 0));
    // ---------------------------------------------------------------- the loop
    keys.push_back(integer_key("workers", &C::workers, 1));
    keys.push_back(integer_key("rollouts_per_worker", &C::rollouts_per_worker, 1));
    keys.push_back(integer_key("epochs", &C::epochs, 1));
    keys.push_back(integer_key("cycles_per_epoch", &C::cycles_per_epoch, 1));
    keys.push_back(integer_key("updates_per_cycle", &C::updates_per_cycle, 0));
    keys.push_back(integer_key("batch_size", &C::batch_size, 1));
    // buffer_size: its range depends on the task's episode length (check_config).
    keys.push_back(integer_key<std::int64_t>("buffer_size", &C::buffer_size,
                                             std::numeric_limits<std::int64_t>::min()));
    keys.push_back(choice_key("buffer_overwrite", &C::buffer_overwrite, "buffer_overwrite",
                              [] { return overwrite_names(); }));
    keys.push_back(integer_key("replay_k", &C::replay_k, 0));
    // ---------------------------------------------------------------- learning
    keys.push_back(number_key("actor_lr", &C::actor_lr, positive(), true));
    keys.push_back(number_key("critic_lr", &C::critic_lr, positive(), true));
    keys.push_back(number_key("rnd_lr", &C::rnd_lr, positive(), true));
    keys.push_back(number_key("gamma", &C::gamma, unit_open(), true));
    keys.push_back(number_key("tau", &C::tau, unit_open_closed(), true));
    keys.push_back(number_key("action_l2", &C::action_l2, non_negative(), true));
    keys.push_back(integer_key("hidden_size", &C::hidden_size, 1));
    keys.push_back(integer_key("hidden_layers", &C::hidden_layers, 1));
    keys.push_back(integer_key("rnd_hidden_size", &C::rnd_hidden_size, 1));
    keys.push_back(number_key("noise_eps", &C::noise_eps, unit_closed(), false));
    keys.push_back(number_key("random_eps", &C::random_eps, unit_closed(), false));
    keys.push_back(number_key("weight_bias", &C::weight_bias, any_number(), true));
    keys.push_back(number_key("weight_min", &C::weight_min, any_number(), true));
    keys.push_back(number_key("weight_max", &C::weight_max, any_number(), true));
    // ---------------------------------------------------------------- evaluation
    keys.push_back(integer_key("evaluation_episodes", &C::evaluation_episodes, 0));
    keys.push_back(integer_key("evaluate_every_cycle_epochs", &C::evaluate_every_cycle_epochs, 0));
    {
      KeySpec spec;
      spec.name = "reset_rejection";
      spec.read = [](C& config, const YAML::Node& node) {
        config.reset_rejection = read_optional_number(node);
      };
      spec.write = [](const C& config) {
        return config.reset_rejection ? yaml_number_text(*config.reset_rejection)
                                      : std::string("null");
      };
      spec.check = [](const C& config) -> CheckResult {
        if (!config.reset_rejection || *config.reset_rejection >= 0.0) return std::nullopt;
        return "must be >= 0 or null, got " + number_text(*config.reset_rejection);
      };
      keys.push_back(std::move(spec));
    }
    // ---------------------------------------------------------------- running
    keys.push_back(integer_key("threads", &C::threads, 1));
    keys.push_back(integer_key("checkpoint_every_epochs", &C::checkpoint_every_epochs, 1));
    keys.push_back(boolean_key("checkpoint_buffers", &C::checkpoint_buffers));
    // ---------------------------------------------------------------- videos
    keys.push_back(integer_key("video_every_epochs", &C::video_every_epochs, 0));
    keys.push_back(integer_key("video_episodes", &C::video_episodes, 1));
    keys.push_back(
        string_key("video_camera", &C::video_camera, [](const std::string& value) -> CheckResult {
          try {
            parse_camera_list(value);
          } catch (const std::invalid_argument& e) {
            return std::string(e.what());
          }
          return std::nullopt;
        }));
    keys.push_back(boolean_key("video_caption", &C::video_caption));
    keys.push_back(boolean_key("video_required", &C::video_required));
    return keys;
  }();
  return specs;
}

// The spec of `key`, or null.
const KeySpec* find_key(std::string_view key) {
  for (const KeySpec& spec : key_specs())
    if (spec.name == key) return &spec;
  return nullptr;
}

// The Levenshtein distance of two strings.
std::size_t edit_distance(std::string_view a, std::string_view b) {
  std::vector<std::size_t> row(b.size() + 1);
  for (std::size_t j = 0; j <= b.size(); ++j) row[j] = j;
  for (std::size_t i = 1; i <= a.size(); ++i) {
    std::size_t diagonal = row[0];
    row[0] = i;
    for (std::size_t j = 1; j <= b.size(); ++j) {
      const std::size_t above = row[j];
      row[j] = std::min({row[j] + 1, row[j - 1] + 1, diagonal + (a[i - 1] == b[j - 1] ? 0 : 1)});
      diagonal = above;
    }
  }
  return row[b.size()];
}

// "unknown key 'K'", with " (did you mean 'X'?)" for the closest key within 2 edits.
std::string unknown_key_message(const std::string& key) {
  std::string message = "unknown key '" + key + "'";
  const std::string* best = nullptr;
  std::size_t best_distance = 3;
  for (const std::string& known : experiment_config_keys()) {
    const std::size_t distance = edit_distance(key, known);
    if (distance < best_distance) {
      best = &known;
      best_distance = distance;
    }
  }
  if (best) message += " (did you mean '" + *best + "'?)";
  return message;
}

// ---------------------------------------------------------------------------------------------
// Where values came from
// ---------------------------------------------------------------------------------------------

// For each key that a file or an override set: where ("FILE:LINE" or "override 'K=V'") and
// when (later settings have larger numbers). Keys never set are reported at `fallback`.
struct Origins {
  std::string fallback;  // where keys at their defaults are reported (the top file)
  std::map<std::string, std::pair<std::string, int>> of_key;
  int next = 0;

  // Records that `where` set `key`, after everything recorded so far.
  void set(const std::string& key, const std::string& where) { of_key[key] = {where, next++}; }
  // Where `key` got its value.
  const std::string& where(const std::string& key) const {
    const auto found = of_key.find(key);
    return found == of_key.end() ? fallback : found->second.first;
  }
  // When `key` got its value (-1: its default).
  int when(const std::string& key) const {
    const auto found = of_key.find(key);
    return found == of_key.end() ? -1 : found->second.second;
  }
};

// "WHERE: key 'K': what" (or "key 'K': what" without a where).
std::string key_message(const std::string& where, const std::string& key, const std::string& what) {
  return (where.empty() ? "" : where + ": ") + "key '" + key + "': " + what;
}

// Checks every key's range, then the checks across keys; the first problem throws ConfigError
// at the origin of the key it names.
void check_config(const ExperimentConfig& config, const Origins& origins) {
  for (const KeySpec& spec : key_specs())
    if (const CheckResult what = spec.check(config))
      throw ConfigError(key_message(origins.where(spec.name), spec.name, *what));

  // buffer_size: at least one episode of the task, at most what a buffer takes.
  const int steps = episode_transitions(config.task);
  if (config.buffer_size < steps)
    throw ConfigError(key_message(origins.where("buffer_size"), "buffer_size",
                                  "must hold at least one episode (" + integer_text(steps) +
                                      " transitions of " + config.task + "), got " +
                                      integer_text(config.buffer_size)));
  if (config.buffer_size > max_buffer_transitions(config.task))
    throw ConfigError(
        key_message(origins.where("buffer_size"), "buffer_size",
                    "must be <= " + integer_text(max_buffer_transitions(config.task)) + ", got " +
                        integer_text(config.buffer_size)));

  // weight_min <= weight_max (as the floats the learner uses), reported at the later of the two.
  if (float(config.weight_min) > float(config.weight_max)) {
    if (origins.when("weight_min") > origins.when("weight_max"))
      throw ConfigError(key_message(origins.where("weight_min"), "weight_min",
                                    "must be <= weight_max (" + number_text(config.weight_max) +
                                        "), got " + number_text(config.weight_min)));
    throw ConfigError(key_message(origins.where("weight_max"), "weight_max",
                                  "must be >= weight_min (" + number_text(config.weight_min) +
                                      "), got " + number_text(config.weight_max)));
  }
}

// ---------------------------------------------------------------------------------------------
// Files
// ---------------------------------------------------------------------------------------------

// "FILE:LINE" of a yaml-cpp mark (1-based; just FILE for a mark without a position).
std::string at(const std::string& file, const YAML::Mark& mark) {
  if (mark.is_null() || mark.line < 0) return file;
  return file + ":" + std::to_string(mark.line + 1);
}

// The files being read, outermost first: how each is shown and its canonical path.
struct FileChain {
  std::vector<std::string> shown;
  std::vector<std::filesystem::path> canonical;
};

// The canonical form of `path` (lexically normal and absolute if it cannot be resolved).
std::filesystem::path canonical_path(const std::string& path) {
  std::error_code error;
  std::filesystem::path canonical = std::filesystem::weakly_canonical(path, error);
  if (error) canonical = std::filesystem::absolute(path, error).lexically_normal();
  return canonical;
}

// Where the documents of a YAML text start, from the parser's events.
class DocumentStarts : public YAML::EventHandler {
 public:
  // One document: where it starts and where its root node is.
  struct Document {
    YAML::Mark start;  // its start (its "---", or its first token)
    YAML::Mark root;   // its root node
  };
  std::vector<Document> documents;  // in text order

  void OnDocumentStart(const YAML::Mark& mark) override {
    documents.push_back({mark, mark});
    root_pending_ = true;
  }
  void OnDocumentEnd() override {}
  void OnNull(const YAML::Mark& mark, YAML::anchor_t) override { node_at(mark); }
  void OnAlias(const YAML::Mark& mark, YAML::anchor_t) override { node_at(mark); }
  void OnScalar(const YAML::Mark& mark, const std::string&, YAML::anchor_t,
                const std::string&) override {
    node_at(mark);
  }
  void OnSequenceStart(const YAML::Mark& mark, const std::string&, YAML::anchor_t,
                       YAML::EmitterStyle::value) override {
    node_at(mark);
  }
  void OnSequenceEnd() override {}
  void OnMapStart(const YAML::Mark& mark, const std::string&, YAML::anchor_t,
                  YAML::EmitterStyle::value) override {
    node_at(mark);
  }
  void OnMapEnd() override {}

 private:
  // Records `mark` as the current document's root when it is its first node.
  void node_at(const YAML::Mark& mark) {
    if (!root_pending_) return;
    documents.back().root = mark;
    root_pending_ = false;
  }
  bool root_pending_ = false;  // the current document's root node is still to come
};

// The YAML document of `path` (null when the file is empty). Throws ConfigError on a file that
// cannot be read, is not YAML, or holds more than one document.
YAML::Node read_document(const std::string& path, const std::string& included_at) {
  const std::string cannot_open =
      included_at.empty() ? path + ": cannot open"
                          : key_message(included_at, "base", "cannot open '" + path + "'");
  std::error_code error;
  if (std::filesystem::is_directory(path, error)) throw ConfigError(cannot_open);
  // Not a device or a pipe: `base: /dev/zero` read without end (found with the fuzz harness).
  const auto status = std::filesystem::status(path, error);
  if (std::filesystem::exists(status) && !std::filesystem::is_regular_file(status))
    throw ConfigError(cannot_open + " (not a regular file)");
  std::ifstream file(path, std::ios::binary);
  if (!file) throw ConfigError(cannot_open);
  std::ostringstream text;
  text << file.rdbuf();
  if (file.bad()) throw ConfigError(cannot_open);

  // The documents, counted up to the second (not YAML::LoadAll: yaml-cpp 0.7's never returns
  // on some malformed text such as ",", whose parser reports empty documents forever without
  // moving on, jbeder/yaml-cpp#1040; found by fuzzing).
  DocumentStarts starts;
  YAML::Node document;
  try {
    std::istringstream stream(text.str());
    YAML::Parser parser(stream);
    while (starts.documents.size() < 2 && parser.HandleNextDocument(starts)) {
    }
    if (starts.documents.size() == 1) document = YAML::Load(text.str());
  } catch (const YAML::Exception& e) {
    throw ConfigError(at(path, e.mark) + ": " + e.msg);
  }
  if (starts.documents.size() > 1) {
    const DocumentStarts::Document& second = starts.documents[1];
    if (second.start.pos == starts.documents[0].start.pos)
      throw ConfigError(at(path, second.start) + ": malformed YAML (no document can be read)");
    throw ConfigError(at(path, second.root) +
                      ": more than one YAML document (a config is one map of keys)");
  }
  return document;
}

// Reads `path` into `config`: its base first (recursively), then its own keys. `included_at`
// is "FILE:LINE" of the `base` key that names it (empty for the top file).
void load_file(const std::string& path, const std::string& included_at, FileChain& chain,
               ExperimentConfig& config, Origins& origins) {
  // A cycle of bases: the chain so far, back to this file.
  const std::filesystem::path canonical = canonical_path(path);
  for (std::size_t i = 0; i < chain.canonical.size(); ++i) {
    if (chain.canonical[i] != canonical) continue;
    std::string cycle;
    for (std::size_t j = i; j < chain.shown.size(); ++j) cycle += chain.shown[j] + " -> ";
    throw ConfigError(key_message(included_at, "base", "cycle of bases: " + cycle + path));
  }

  const YAML::Node document = read_document(path, included_at);
  if (!document.IsDefined() || document.IsNull()) return;  // an empty file: no keys
  if (!document.IsMap())
    throw ConfigError(at(path, document.Mark()) + ": the top level must be a map of keys, got " +
                      (document.IsSequence() ? std::string("a sequence") : describe(document)));

  // The keys (checked for duplicates), and the base.
  struct Entry {
    std::string key;    // the key
    std::string where;  // "FILE:LINE"
    YAML::Node value;   // its value
  };
  std::vector<Entry> entries;
  std::map<std::string, int> line_of_key;
  std::optional<YAML::Node> base;
  std::string base_at;
  for (const auto& entry : document) {
    const YAML::Node key_node = entry.first;
    const std::string where = at(path, key_node.Mark());
    if (!key_node.IsScalar())
      throw ConfigError(where + ": expected a key name, got " + describe(key_node));
    const std::string key = key_node.Scalar();
    const auto [previous, inserted] = line_of_key.emplace(key, key_node.Mark().line + 1);
    if (!inserted)
      throw ConfigError(key_message(
          where, key, "set twice (also on line " + std::to_string(previous->second) + ")"));
    if (key == "base") {
      base = entry.second;
      base_at = where;
      continue;
    }
    if (!find_key(key)) throw ConfigError(where + ": " + unknown_key_message(key));
    entries.push_back(Entry{key, where, entry.second});
  }

  chain.shown.push_back(path);
  chain.canonical.push_back(canonical);
  if (base) {
    std::string base_name;
    try {
      base_name = read_string(*base);
    } catch (const ValueError& e) {
      throw ConfigError(key_message(base_at, "base", e.what + " (a config file)"));
    }
    if (base_name.empty()) throw ConfigError(key_message(base_at, "base", "names no file"));
    const std::filesystem::path base_path =
        (std::filesystem::path(path).parent_path() / base_name).lexically_normal();
    load_file(base_path.string(), base_at, chain, config, origins);
  }
  chain.shown.pop_back();
  chain.canonical.pop_back();

  for (const Entry& entry : entries) {
    try {
      find_key(entry.key)->read(config, entry.value);
    } catch (const ValueError& e) {
      throw ConfigError(key_message(entry.where, entry.key, e.what));
    }
    origins.set(entry.key, entry.where);
  }
}

// ---------------------------------------------------------------------------------------------
// Overrides
// ---------------------------------------------------------------------------------------------

// `text` without blanks at either end.
std::string trimmed(std::string_view text) {
  const auto blank = [](char c) { return c == ' ' || c == '\t'; };
  while (!text.empty() && blank(text.front())) text.remove_prefix(1);
  while (!text.empty() && blank(text.back())) text.remove_suffix(1);
  return std::string(text);
}

// Reads one "key=value" override into `config` (types checked, ranges not) and returns its key.
std::string read_override(ExperimentConfig& config, const std::string& override_text) {
  const std::string prefix = "override '" + override_text + "'";
  const std::size_t equals = override_text.find('=');
  if (equals == std::string::npos) throw ConfigError(prefix + ": expected key=value");
  const std::string key = trimmed(std::string_view(override_text).substr(0, equals));
  if (key.empty()) throw ConfigError(prefix + ": expected key=value (no key before '=')");
  if (key == "base")
    throw ConfigError(key_message(prefix, key, "can only be set in a config file"));
  const KeySpec* spec = find_key(key);
  if (!spec) throw ConfigError(prefix + ": " + unknown_key_message(key));

  YAML::Node value;
  try {
    value = YAML::Load(override_text.substr(equals + 1));
  } catch (const YAML::Exception& e) {
    throw ConfigError(key_message(prefix, key, e.msg));
  }
  try {
    spec->read(config, value);
  } catch (const ValueError& e) {
    throw ConfigError(key_message(prefix, key, e.what));
  }
  return key;
}

}  // namespace

// ---------------------------------------------------------------------------------------------
// Keys
// ---------------------------------------------------------------------------------------------

const std::vector<std::string>& experiment_config_keys() {
  static const std::vector<std::string> names = [] {
    std::vector<std::string> all;
    for (const KeySpec& spec : key_specs()) all.push_back(spec.name);
    return all;
  }();
  return names;
}

// ---------------------------------------------------------------------------------------------
// Loading and checking
// ---------------------------------------------------------------------------------------------

ExperimentConfig load_experiment_config(const std::string& path,
                                        const std::vector<std::string>& overrides) {
  ExperimentConfig config;
  Origins origins;
  origins.fallback = path;
  FileChain chain;
  load_file(path, "", chain, config, origins);
  for (const std::string& override_text : overrides)
    origins.set(read_override(config, override_text), "override '" + override_text + "'");
  config.source_file = path;
  check_config(config, origins);
  return config;
}

void apply_override(ExperimentConfig& config, const std::string& override_text) {
  ExperimentConfig changed = config;
  const std::string key = read_override(changed, override_text);
  if (const CheckResult what = find_key(key)->check(changed))
    throw ConfigError(key_message("override '" + override_text + "'", key, *what));
  config = std::move(changed);
}

void validate(const ExperimentConfig& config, const std::string& where) {
  Origins origins;
  origins.fallback = where;
  check_config(config, origins);
}

// ---------------------------------------------------------------------------------------------
// Writing
// ---------------------------------------------------------------------------------------------

std::string to_yaml(const ExperimentConfig& config) {
  std::string yaml = "# nsr-bullet experiment config, every key resolved";
  if (!config.source_file.empty()) {
    std::string source = config.source_file;
    std::replace(source.begin(), source.end(), '\n', ' ');
    yaml += " (from " + source + ", its bases and the overrides)";
  }
  yaml += "\n";
  for (const KeySpec& spec : key_specs()) yaml += spec.name + ": " + spec.write(config) + "\n";
  return yaml;
}

// ---------------------------------------------------------------------------------------------
// The learner's settings
// ---------------------------------------------------------------------------------------------

rl::TrainerSettings to_trainer_settings(const ExperimentConfig& config) {
  validate(config, config.source_file);
  rl::TrainerSettings settings;
  // The loop.
  settings.workers = config.workers;
  settings.rollouts_per_worker = config.rollouts_per_worker;
  settings.epochs = config.epochs;
  settings.cycles_per_epoch = config.cycles_per_epoch;
  settings.updates_per_cycle = config.updates_per_cycle;
  settings.batch_size = config.batch_size;
  // Replay and HER.
  settings.buffer_transitions = config.buffer_size;
  settings.overwrite = config.buffer_overwrite == "random" ? rl::OverwritePolicy::kRandomOverwrite
                                                           : rl::OverwritePolicy::kFifo;
  settings.replay_k = config.replay_k;
  // Exploration.
  settings.noise_eps = config.noise_eps;
  settings.random_eps = config.random_eps;
  // Evaluation.
  settings.evaluation_episodes_per_worker = config.evaluation_episodes;
  settings.evaluate_every_cycle_epochs = config.evaluate_every_cycle_epochs;
  settings.reset_rejection_threshold = config.reset_rejection;
  // NSR.
  settings.weighting = rl::parse_weighting_mode(config.method);
  settings.weighting_parameters.bias = float(config.weight_bias);
  settings.weighting_parameters.min = float(config.weight_min);
  settings.weighting_parameters.max = float(config.weight_max);
  settings.rnd.hidden_size = config.rnd_hidden_size;
  settings.rnd.learning_rate = float(config.rnd_lr);
  // Networks.
  settings.ddpg.hidden_size = config.hidden_size;
  settings.ddpg.hidden_layers = config.hidden_layers;
  settings.ddpg.actor_learning_rate = float(config.actor_lr);
  settings.ddpg.critic_learning_rate = float(config.critic_lr);
  settings.ddpg.gamma = float(config.gamma);
  settings.ddpg.tau = float(config.tau);
  settings.ddpg.action_l2 = float(config.action_l2);
  // Randomness and threads.
  settings.seed = config.seed;
  settings.threads = config.threads;
  return settings;
}

}  // namespace nsr::experiments
