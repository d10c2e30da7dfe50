#pragma once
// Text from a user's file or command line made safe to quote in a one-line error message:
// control characters (line breaks, tabs, terminal escapes) written as escapes. The URDF
// loader's errors and the project's error types that promise one line (experiments'
// ConfigError, SweepError, cli::UsageError) pass their messages through it; found by fuzzing
// (docs/reliability.md, "Fuzzing"). In sim/, the lowest folder that quotes a user's text.

#include <string>
#include <string_view>

namespace nsr::sim {

// `text` with every control character (below 0x20, and 0x7f) written as \n, \r, \t or \xNN,
// and every other byte as it is (UTF-8 is kept), so that a message quoting it stays one line.
inline std::string printable_text(std::string_view text) {
  static constexpr char kHex[] = "0123456789abcdef";
  std::string printable;
  printable.reserve(text.size());
  for (const char c : text) {
    const auto byte = static_cast<unsigned char>(c);
    if (c == '\n') {
      printable += "\\n";
    } else if (c == '\r') {
      printable += "\\r";
    } else if (c == '\t') {
      printable += "\\t";
    } else if (byte < 0x20 || byte == 0x7f) {
      printable += "\\x";
      printable += kHex[byte >> 4];
      printable += kHex[byte & 0xf];
    } else {
      printable += c;
    }
  }
  return printable;
}

}  // namespace nsr::sim
