#pragma once
// Binary reading and writing of flat parameter blocks, shared by the networks' checkpoints.

#include <istream>
#include <ostream>
#include <stdexcept>
#include <string>

#include "rl/tensor.h"

namespace nsr::rl {

// Writes the block's size and its floats.
inline void write_block(std::ostream& out, const Vector& block) {
  const std::int64_t size = block.size();
  out.write(reinterpret_cast<const char*>(&size), sizeof size);
  out.write(reinterpret_cast<const char*>(block.data()), size * std::int64_t(sizeof(float)));
}

// Reads a block written by `write_block` into `block`, which must already have the size; throws
// std::runtime_error naming `what` on a size mismatch or a short stream.
inline void read_block(std::istream& in, Vector& block, const std::string& what) {
  std::int64_t size = -1;
  in.read(reinterpret_cast<char*>(&size), sizeof size);
  if (!in) throw std::runtime_error(what + ": stream ends early");
  if (size != block.size())
    throw std::runtime_error(what + ": " + std::to_string(size) + " values, expected " +
                             std::to_string(block.size()));
  Vector values(size);
  in.read(reinterpret_cast<char*>(values.data()), size * std::int64_t(sizeof(float)));
  if (!in) throw std::runtime_error(what + ": stream ends early");
  block = values;
}

}  // namespace nsr::rl
