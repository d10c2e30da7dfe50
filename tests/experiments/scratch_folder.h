#pragma once
// A fresh, empty scratch folder per test, named after the test and the process.

#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <string>

namespace nsr::test_support {

// Creates (emptied first) <temp>/<prefix>_<pid>_<current test name>/ and returns its path.
inline std::filesystem::path fresh_test_folder(const std::string& prefix) {
  const std::filesystem::path folder =
      std::filesystem::temp_directory_path() /
      (prefix + "_" + std::to_string(::getpid()) + "_" +
       ::testing::UnitTest::GetInstance()->current_test_info()->name());
  std::filesystem::remove_all(folder);
  std::filesystem::create_directories(folder);
  return folder;
}

}  // namespace nsr::test_support
