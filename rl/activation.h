#pragma once
// The activation functions of the dense layers.

#include <string_view>

namespace nsr::rl {

// What a dense layer applies to W x + b.
enum class Activation {
  kIdentity,  // none (critic output, RND outputs)
  kRelu,      // max(0, z) (hidden layers)
  kTanh,      // tanh(z) (actor output)
};

// The activation's name, for messages.
constexpr std::string_view activation_name(Activation activation) {
  switch (activation) {
    case Activation::kIdentity:
      return "identity";
    case Activation::kRelu:
      return "relu";
    case Activation::kTanh:
      return "tanh";
  }
  return "?";
}

}  // namespace nsr::rl
