// Tests of experiments/run_folder: the CPU model read from /proc/cpuinfo texts, YAML quoting,
// and a new run's metadata.yaml (commit, dirty flag, host, CPU model and count).

#include "experiments/run_folder.h"

#include <gtest/gtest.h>
#include <yaml-cpp/yaml.h>

#include <filesystem>
#include <string>
#include <thread>

#include "experiments/build_info.h"
#include "tests/experiments/scratch_folder.h"

namespace nsr::experiments {
namespace {

namespace fs = std::filesystem;

TEST(RunFolderTest, CpuModelFromCpuinfo) {
  const std::string x86 =
      "processor\t: 0\nvendor_id\t: GenuineIntel\nmodel\t\t: 85\n"
      "model name\t: Intel(R) Xeon(R) Gold 6148 CPU @ 2.40GHz\nflags\t\t: fpu\n\n"
      "processor\t: 1\nmodel name\t: Intel(R) Xeon(R) Gold 6148 CPU @ 2.40GHz\n";
  EXPECT_EQ(cpu_model_from_cpuinfo(x86), "Intel(R) Xeon(R) Gold 6148 CPU @ 2.40GHz");
  const std::string arm =
      "processor\t: 0\nBogoMIPS\t: 48.00\nCPU part\t: 0xd0c\n\n"
      "Model\t: Raspberry Pi 4 Model B Rev 1.4\n";
  EXPECT_EQ(cpu_model_from_cpuinfo(arm), "Raspberry Pi 4 Model B Rev 1.4");
  EXPECT_EQ(cpu_model_from_cpuinfo("processor\t: 0\nmodel name\t:\n"), "unknown");
  EXPECT_EQ(cpu_model_from_cpuinfo(""), "unknown");
  EXPECT_FALSE(read_cpu_model().empty());
}

TEST(RunFolderTest, YamlQuotedReadsBack) {
  for (const std::string text : {"AMD EPYC 7B13", "a: b # c", "quote \" and \\ backslash", ""}) {
    const YAML::Node node = YAML::Load("cpu: " + yaml_quoted(text));
    EXPECT_EQ(node["cpu"].as<std::string>(), text) << yaml_quoted(text);
  }
}

TEST(RunFolderTest, MetadataNamesTheCommitHostAndCpu) {
  const fs::path folder = test_support::fresh_test_folder("nsr_run_folder_test");
  ExperimentConfig config;
  config.runs_dir = (folder / "runs").string();
  config.name = "meta";
  const RunFolder run(RunFolder::path_for(config));
  EXPECT_EQ(run.recorded_simulator(), "");  // no metadata yet
  run.create(config, GitState{"0123abcd", true, true}, GitState{"0123abcd", true, true}, 1,
             "89abcdef01234567");
  const YAML::Node metadata = YAML::LoadFile(run.metadata_file().string());
  EXPECT_EQ(metadata["git_commit"].as<std::string>(), "0123abcd");
  EXPECT_FALSE(metadata["source_commit"]);  // the source tree is what was built
  EXPECT_EQ(metadata["simulator"].as<std::string>(), "89abcdef01234567");
  EXPECT_EQ(run.recorded_simulator(), "89abcdef01234567");
  EXPECT_EQ(metadata["git_dirty"].as<std::string>(), "true");
  EXPECT_FALSE(metadata["host"].as<std::string>().empty());
  EXPECT_EQ(metadata["cpu"].as<std::string>(), read_cpu_model());
  EXPECT_EQ(metadata["cpu_count"].as<unsigned>(), std::thread::hardware_concurrency());
  fs::remove_all(folder);
}

TEST(RunFolderTest, MetadataNamesTheBuildsCommitAndTheSourceTreesWhereTheyDiffer) {
  const fs::path folder = test_support::fresh_test_folder("nsr_run_folder_test");
  ExperimentConfig config;
  config.runs_dir = (folder / "runs").string();
  // A `git pull` after the build: the tree is at another commit.
  config.name = "pulled";
  RunFolder(RunFolder::path_for(config))
      .create(config, GitState{"1111aaaa", false, true}, GitState{"2222bbbb", false, true}, 1,
              "89abcdef01234567");
  YAML::Node metadata = YAML::LoadFile(RunFolder(RunFolder::path_for(config)).metadata_file());
  EXPECT_EQ(metadata["git_commit"].as<std::string>(), "1111aaaa");
  EXPECT_EQ(metadata["git_dirty"].as<std::string>(), "false");
  EXPECT_EQ(metadata["source_commit"].as<std::string>(), "2222bbbb");
  EXPECT_EQ(metadata["source_dirty"].as<std::string>(), "false");
  // An edit after the build: same commit, the tree now dirty.
  config.name = "edited";
  RunFolder(RunFolder::path_for(config))
      .create(config, GitState{"1111aaaa", false, true}, GitState{"1111aaaa", true, true}, 1,
              "89abcdef01234567");
  metadata = YAML::LoadFile(RunFolder(RunFolder::path_for(config)).metadata_file());
  EXPECT_EQ(metadata["source_commit"].as<std::string>(), "1111aaaa");
  EXPECT_EQ(metadata["source_dirty"].as<std::string>(), "true");
  // An installed program (no source checkout): the build's commit only.
  config.name = "installed";
  RunFolder(RunFolder::path_for(config))
      .create(config, GitState{"1111aaaa", false, true}, GitState{}, 1, "89abcdef01234567");
  metadata = YAML::LoadFile(RunFolder(RunFolder::path_for(config)).metadata_file());
  EXPECT_EQ(metadata["git_commit"].as<std::string>(), "1111aaaa");
  EXPECT_FALSE(metadata["source_commit"]);
  fs::remove_all(folder);
}

TEST(RunFolderTest, BuildGitStateIsTheCommitCompiledIn) {
  const GitState build = build_git_state();
  EXPECT_EQ(build.commit, kBuildCommit);
  EXPECT_EQ(build.dirty, kBuildDirty);
  EXPECT_EQ(build.known, build.commit != "unknown");
}

}  // namespace
}  // namespace nsr::experiments
