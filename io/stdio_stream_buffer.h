#pragma once
// A C++ output stream buffer over a C stdio stream (FILE*), so that code writing to a
// std::ostream and code writing to a FILE* (libpng, the checkpoint writer) can write the same
// file (io/atomic_file_writer).

#include <cstdio>
#include <streambuf>
#include <vector>

namespace nsr::io {

// A buffered std::streambuf that passes its bytes on to a FILE* with fwrite: when its own
// buffer is full, on sync() (std::ostream::flush) and on destruction. A failed fwrite makes the
// stream's next output fail (badbit); the reason is the FILE*'s owner's to report.
class StdioStreamBuffer final : public std::streambuf {
 public:
  // Writes to `file` (not owned, must outlive the buffer).
  explicit StdioStreamBuffer(std::FILE* file);
  // Passes what is still buffered on to the FILE* (errors ignored: call sync() to see them).
  ~StdioStreamBuffer() override;
  StdioStreamBuffer(const StdioStreamBuffer&) = delete;
  StdioStreamBuffer& operator=(const StdioStreamBuffer&) = delete;

 protected:
  // Passes the buffer on, then buffers `ch` (unless eof); eof on a failed write.
  int_type overflow(int_type ch) override;
  // Buffers `data`, or for a block larger than the buffer writes it straight through.
  std::streamsize xsputn(const char* data, std::streamsize n) override;
  // Passes the buffer on to the FILE* (not fflush: the FILE* keeps its own buffer); -1 on a
  // failed write.
  int sync() override;

 private:
  // Writes the buffered bytes with fwrite; false when fwrite wrote fewer.
  bool pass_on();

  std::FILE* file_;          // where the bytes go
  std::vector<char> bytes_;  // the put area
};

}  // namespace nsr::io
