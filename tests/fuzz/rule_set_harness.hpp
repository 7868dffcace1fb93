// The rule-set harnesses (FLL, FIS, FCL, JSON): read, then, for an engine
// that reads, check that writing it is a fixed point (write, read back,
// write again: the same text), so a reader that mis-reads what the writer
// wrote (a name growing on every round trip) is a finding too.
#pragma once

#include <string>
#include <vector>

#include "flctune/core/formats.hpp"
#include "fuzz_support.hpp"

namespace flctune::fuzz {

// Whole-file problems every rule-set reader reports with line 0.
inline const Unlocated kRuleSetUnlocated{{"invalid engine (", "expected ", "unknown rule-set format"}};

// Writes with `write` (which may throw std::invalid_argument for what the
// format cannot hold, as the writers document), reads back with `read`:
// the text must read and write back unchanged.
template <class Write, class Read>
void CheckFixedPoint(const core::Engine& engine, Write&& write, Read&& read, const std::string& what) {
  std::string first;
  try {
    first = write(engine);
  } catch (const std::invalid_argument&) {
    return;  // documented: the format cannot hold this engine
  }
  core::Engine again;
  try {
    again = read(first);
  } catch (const ParseError& e) {
    Finding(what + ": the written text does not read back: " + e.what() + "\n--- written:\n" + first);
  }
  const std::string second = write(again);
  if (second != first) Finding(what + ": write(read(write(e))) != write(e)\n--- first:\n" + first + "\n--- second:\n" + second);
}

inline void FuzzRuleSet(const std::uint8_t* data, std::size_t size, core::RuleSetFormat format) {
  const std::string name = std::string("fuzz.") + core::ToString(format);
  core::Engine engine;
  bool read = false;
  ExpectOnlyParseErrors(
      [&] {
        engine = core::ReadRuleSet(Text(data, size), format, name);
        read = true;
      },
      &kRuleSetUnlocated);
  if (!read || !core::RuleSetProblems(engine).empty()) return;  // FLL returns invalid engines as they are
  CheckFixedPoint(
      engine, [&](const core::Engine& e) { return core::WriteRuleSet(e, format); },
      [&](const std::string& t) { return core::ReadRuleSet(t, format, name + " (written)"); }, name);
}

}  // namespace flctune::fuzz
