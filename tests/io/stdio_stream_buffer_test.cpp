// Tests of io/stdio_stream_buffer: a std::ostream over a FILE* passes small and large writes on
// in order, at flush and on destruction, and a failed fwrite fails the stream.

#include "io/stdio_stream_buffer.h"

#include <gtest/gtest.h>

#include <cstdio>
#include <ostream>
#include <string>

namespace nsr::io {
namespace {

// What `file` holds from its start (its position at the end again afterwards).
std::string contents(std::FILE* file) {
  std::fflush(file);
  std::rewind(file);
  std::string text;
  char buffer[4096];
  for (std::size_t n; (n = std::fread(buffer, 1, sizeof buffer, file)) > 0;) text.append(buffer, n);
  std::fseek(file, 0, SEEK_END);
  return text;
}

TEST(StdioStreamBufferTest, SmallAndLargeWritesArriveInOrderAtFlush) {
  std::FILE* file = std::tmpfile();
  ASSERT_NE(file, nullptr);
  const std::string large(20000, 'L');
  {
    StdioStreamBuffer buffer(file);
    std::ostream stream(&buffer);
    stream << "a" << 1 << ',' << 2.5 << '\n';
    EXPECT_EQ(contents(file), "");  // still in the stream's buffer
    stream << large << "b";
    stream.flush();
    EXPECT_TRUE(stream.good());
    EXPECT_EQ(contents(file), "a1,2.5\n" + large + "b");
    stream << "tail";
  }  // destruction passes the rest on
  EXPECT_EQ(contents(file), "a1,2.5\n" + large + "btail");
  std::fclose(file);
}

TEST(StdioStreamBufferTest, AFailedWriteFailsTheStream) {
  std::FILE* file = std::fopen("/dev/full", "w");  // every write: ENOSPC
  if (file == nullptr) GTEST_SKIP() << "no /dev/full";
  std::setvbuf(file, nullptr, _IONBF, 0);  // so that fwrite itself fails
  {
    StdioStreamBuffer buffer(file);
    std::ostream stream(&buffer);
    stream << "no room";
    stream.flush();
    EXPECT_TRUE(stream.bad());
  }
  std::fclose(file);
}

}  // namespace
}  // namespace nsr::io
