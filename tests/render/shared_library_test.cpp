// Tests of render/shared_library: functions taken from a library opened at run time, and the
// one-line errors for a library or a symbol that is not there.

#include "render/shared_library.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cstring>
#include <stdexcept>
#include <string>

namespace nsr::render {
namespace {

using ::testing::HasSubstr;
using ::testing::Not;
using ::testing::StartsWith;

TEST(SharedLibrary, ResolvesAFunction) {
  const SharedLibrary library("libc.so.6", "test the loader");
  decltype(&::strlen) length = nullptr;
  library.resolve(length, "strlen");
  ASSERT_NE(length, nullptr);
  EXPECT_EQ(length("render"), 6u);
  EXPECT_EQ(library.soname(), "libc.so.6");
}

TEST(SharedLibrary, AMissingLibraryIsAOneLineError) {
  try {
    SharedLibrary("libnsr_no_such_library.so.1", "test the loader");
    FAIL() << "no exception";
  } catch (const std::runtime_error& failure) {
    const std::string message = failure.what();
    EXPECT_THAT(
        message,
        StartsWith("cannot load libnsr_no_such_library.so.1 (needed to test the loader): "));
    EXPECT_THAT(message, HasSubstr("libnsr_no_such_library.so.1: cannot open shared object file"));
    EXPECT_THAT(message, Not(HasSubstr("\n")));
  }
}

TEST(SharedLibrary, AMissingSymbolIsAOneLineError) {
  const SharedLibrary library("libc.so.6", "test the loader");
  try {
    library.symbol("nsr_no_such_function");
    FAIL() << "no exception";
  } catch (const std::runtime_error& failure) {
    const std::string message = failure.what();
    EXPECT_THAT(message, StartsWith("cannot find nsr_no_such_function in libc.so.6 (needed to "
                                    "test the loader): "));
    EXPECT_THAT(message, HasSubstr("nsr_no_such_function"));
    EXPECT_THAT(message, Not(HasSubstr("\n")));
  }
}

}  // namespace
}  // namespace nsr::render
