#pragma once
// What this build is: the project's version, the git commit it was built from (fixed at build
// time, not read from the checkout when a command runs), the build type, the instruction set
// it was compiled for and whether it has rendering (experiments/rendering.h). `nsr --version`
// prints it.

#include <string>

namespace nsr::experiments {

// The commit (40 hex digits, or "unknown" outside a git checkout) and whether tracked files
// differed from it when the build ran (generated: cmake/write_build_commit.cmake).
extern const char* const kBuildCommit;
extern const bool kBuildDirty;

// "nsr-bullet 0.1.0, commit 1a2b3c4d5e6f (dirty), Release, x86-64 with AVX-512 (-march=native),
// rendering: yes" ("rendering: no" in a build configured with -DNSR_WITH_RENDER=OFF).
std::string build_description();

}  // namespace nsr::experiments
