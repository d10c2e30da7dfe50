#include "experiments/build_info.h"

#include "experiments/cpu_check.h"
#include "experiments/rendering.h"

namespace nsr::experiments {

namespace {

// The widest vector instruction set the compiler was allowed to use.
const char* instruction_set() {
#if defined(__AVX512F__)
  return "x86-64 with AVX-512";
#elif defined(__AVX2__)
  return "x86-64 with AVX2";
#elif defined(__AVX__)
  return "x86-64 with AVX";
#elif defined(__SSE4_2__)
  return "x86-64 with SSE4.2";
#elif defined(__x86_64__)
  return "x86-64";
#else
  return "not x86-64";
#endif
}

}  // namespace

std::string build_description() {
  const std::string commit = kBuildCommit;
  std::string text = std::string("nsr-bullet ") + NSR_VERSION + ", commit " + commit.substr(0, 12) +
                     (kBuildDirty ? " (dirty)" : "") + ", " + NSR_BUILD_TYPE + ", " +
                     instruction_set();
  return text + " (-march=" + kBuildArchitecture +
         "), rendering: " + (kRenderingBuilt ? "yes" : "no");
}

}  // namespace nsr::experiments
