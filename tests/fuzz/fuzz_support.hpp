// What every harness under tests/fuzz/ treats as a finding.
//
// A reader given arbitrary bytes may only return a value or throw its
// documented error, flctune::ParseError "file:line: message". Anything else
// is a finding and aborts, so libFuzzer (and the replay driver that `make
// test` runs on the regression corpora) report it:
//   - any other exception type (std::out_of_range from a library, a bare
//     std::invalid_argument, ...);
//   - a ParseError that names no file, has an empty message, or, for a
//     reader whose errors are all located, has line 0 where a line is known;
//   - a violated invariant the harness checks (a rule set that does not read
//     back to the same text after one write).
// Crashes, sanitizer reports, hangs (-timeout=5) and memory over 2 GiB
// (-rss_limit_mb=2048) are libFuzzer's to report (scripts/fuzz).
#pragma once

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <initializer_list>
#include <string>

#include "flctune/base/error.hpp"

namespace flctune::fuzz {

inline std::string Text(const std::uint8_t* data, std::size_t size) {
  return std::string(reinterpret_cast<const char*>(data), size);
}

[[noreturn]] inline void Finding(const std::string& what) {
  std::fprintf(stderr, "fuzz finding: %s\n", what.c_str());
  std::fflush(stderr);
  std::abort();
}

// Messages that may have line 0: problems of the whole file, not of a line.
struct Unlocated {
  std::initializer_list<const char*> prefixes;
  bool Allows(const std::string& message) const {
    for (const char* p : prefixes) {
      if (message.rfind(p, 0) == 0) return true;
    }
    return false;
  }
};

// Runs `read`; a ParseError is the documented outcome, anything else a finding.
// With `unlocated` set, a ParseError of line 0 must start with one of its prefixes.
template <class F>
void ExpectOnlyParseErrors(F&& read, const Unlocated* unlocated = nullptr) {
  try {
    read();
  } catch (const ParseError& e) {
    if (e.file().empty()) Finding(std::string("ParseError without a file: ") + e.what());
    if (e.message().empty()) Finding(std::string("ParseError without a message: ") + e.what());
    if (unlocated != nullptr && e.line() <= 0 && !unlocated->Allows(e.message())) {
      Finding(std::string("ParseError without a line: ") + e.what());
    }
  } catch (const std::exception& e) {
    Finding(std::string("undocumented exception: ") + e.what());
  }
  // Anything not derived from std::exception escapes to libFuzzer as is.
}

}  // namespace flctune::fuzz
