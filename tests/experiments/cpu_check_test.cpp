// The startup CPU check (experiments/cpu_check): the first missing extension is found in the
// build's order, its message is one line naming it and the options to rebuild with, and the
// real `nsr` started on a "CPU" that lacks an extension of its build (one hidden by the test
// hook NSR_TEST_HIDE_CPU_FEATURE) prints that line and exits 2 before doing anything.

#include "experiments/cpu_check.h"

#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <string>

#include "tests/experiments/child_process.h"
#include "tests/experiments/scratch_folder.h"

namespace nsr::experiments {
namespace {

namespace fs = std::filesystem;

// A CPU with everything but AVX2.
bool everything_but_avx2(const char* name) { return std::strcmp(name, "avx2") != 0; }

TEST(CpuCheckTest, FirstMissingFeatureInTheBuildsOrder) {
  const char* const required[] = {"sse4.2", "avx", "avx2", "fma", nullptr};
  EXPECT_STREQ(first_missing_cpu_feature(required, everything_but_avx2), "avx2");
  const char* const narrow[] = {"sse4.2", "avx", nullptr};
  EXPECT_EQ(first_missing_cpu_feature(narrow, everything_but_avx2), nullptr);
  const char* const none[] = {nullptr};
  EXPECT_EQ(first_missing_cpu_feature(none, everything_but_avx2), nullptr);
}

TEST(CpuCheckTest, ThisCpuHasEverythingTheBuildNeeds) {
  // This test runs, so the check passed at its start; every name is one the check knows.
  for (const char* const* feature = kRequiredCpuFeatures; *feature; ++feature)
    EXPECT_TRUE(cpu_has_feature(*feature)) << *feature;
  EXPECT_EQ(first_missing_cpu_feature(kRequiredCpuFeatures, cpu_has_feature), nullptr);
}

TEST(CpuCheckTest, MessageIsOneLineNamingTheFeatureAndTheOption) {
  char line[512];
  const int length = missing_cpu_feature_message("avx512f", line, sizeof line);
  const std::string text(line, std::size_t(length));
  EXPECT_EQ(text.rfind("nsr-bullet: this CPU lacks avx512f, which this build was compiled for "
                       "(NSR_ARCH=",
                       0),
            0u)
      << text;
  EXPECT_NE(text.find("-DNSR_ARCH=x86-64-v3"), std::string::npos) << text;
  EXPECT_EQ(text.find('\n'), text.size() - 1) << text;
  char tiny[8];
  EXPECT_EQ(missing_cpu_feature_message("avx512f", tiny, sizeof tiny), 7);  // cut, terminated
  EXPECT_EQ(std::strlen(tiny), 7u);
}

TEST(CpuCheckTest, ProgramOnACpuWithoutAnExtensionOfItsBuildSaysSoAndExits2) {
  if (!kRequiredCpuFeatures[0]) GTEST_SKIP() << "this build needs no extension (NSR_ARCH=x86-64)";
  // The widest extension the build needs, hidden from the check.
  const char* widest = kRequiredCpuFeatures[0];
  for (const char* const* feature = kRequiredCpuFeatures; *feature; ++feature) widest = *feature;
  const fs::path folder = test_support::fresh_test_folder("nsr_cpu_check_test");
  const fs::path output = folder / "output.txt";
  setenv("NSR_TEST_HIDE_CPU_FEATURE", widest, 1);
  // A command that would write a run folder, were it to start.
  const pid_t pid =
      test_support::start_process(NSR_PROGRAM,
                                  {"train", NSR_PROJECT_DIR "/experiments/quickstart.yaml",
                                   "runs_dir=" + (folder / "runs").string()},
                                  output);
  unsetenv("NSR_TEST_HIDE_CPU_FEATURE");
  ASSERT_GT(pid, 0);
  int status = 0;
  ASSERT_EQ(waitpid(pid, &status, 0), pid);
  ASSERT_TRUE(WIFEXITED(status)) << "signal " << WTERMSIG(status);
  EXPECT_EQ(WEXITSTATUS(status), 2);
  const std::string text = test_support::read_text(output);
  EXPECT_EQ(text.rfind("nsr-bullet: this CPU lacks " + std::string(widest) + ", ", 0), 0u) << text;
  EXPECT_EQ(text.find('\n'), text.size() - 1) << text;  // one line, nothing else
  EXPECT_FALSE(fs::exists(folder / "runs"));            // nothing ran
  fs::remove_all(folder);
}

}  // namespace
}  // namespace nsr::experiments
