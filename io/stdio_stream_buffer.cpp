// A C++ output stream buffer over a C stdio stream (see stdio_stream_buffer.h).

#include "io/stdio_stream_buffer.h"

#include <cstddef>

namespace nsr::io {

namespace {

// Bytes buffered before they are passed on to the FILE*.
constexpr std::size_t kBufferSize = 8192;

}  // namespace

StdioStreamBuffer::StdioStreamBuffer(std::FILE* file) : file_(file), bytes_(kBufferSize) {
  setp(bytes_.data(), bytes_.data() + bytes_.size());
}

StdioStreamBuffer::~StdioStreamBuffer() { pass_on(); }

bool StdioStreamBuffer::pass_on() {
  const std::size_t count = std::size_t(pptr() - pbase());
  const std::size_t written = count == 0 ? 0 : std::fwrite(pbase(), 1, count, file_);
  setp(bytes_.data(), bytes_.data() + bytes_.size());
  return written == count;
}

StdioStreamBuffer::int_type StdioStreamBuffer::overflow(int_type ch) {
  if (!pass_on()) return traits_type::eof();
  if (traits_type::eq_int_type(ch, traits_type::eof())) return traits_type::not_eof(ch);
  *pptr() = traits_type::to_char_type(ch);
  pbump(1);
  return ch;
}

std::streamsize StdioStreamBuffer::xsputn(const char* data, std::streamsize n) {
  if (n <= 0) return 0;
  if (n <= epptr() - pptr()) {
    traits_type::copy(pptr(), data, std::size_t(n));
    pbump(int(n));
    return n;
  }
  if (!pass_on()) return 0;
  if (std::size_t(n) < bytes_.size()) {
    traits_type::copy(pptr(), data, std::size_t(n));
    pbump(int(n));
    return n;
  }
  return std::streamsize(std::fwrite(data, 1, std::size_t(n), file_));
}

int StdioStreamBuffer::sync() { return pass_on() ? 0 : -1; }

}  // namespace nsr::io
