#pragma once
// A fingerprint of the simulator as built, for run provenance: two builds with the same
// fingerprint step every task bit for bit alike (as far as a short probe can tell), so a run
// can be resumed by either without mixing two simulators.

#include <string>

namespace nsr::sim {

// 16 hex digits: a hash (FNV-1a, 64 bits) of every observation of a short fixed rollout of each
// of the four tasks (8 env steps each, the fingers on the table and the object struck). Any
// change of the physics, its parameters or its rounding changes it; rebuilding the same code
// with the same compiler and flags for the same CPU does not. `exact_mujoco_joints`: the arm
// model the tasks use (FetchTaskConfig's). About 0.1 s.
std::string simulator_fingerprint(bool exact_mujoco_joints);

// The fingerprint of the default simulator (the tasks' default configs), computed once.
const std::string& default_simulator_fingerprint();

}  // namespace nsr::sim
