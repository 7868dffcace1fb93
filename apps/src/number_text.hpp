// A number for the Markdown reports (comparison.md, study.md): printf's
// `format`, or "n/a" for NaN. Shared so the two reports print alike.
#pragma once

#include <cmath>
#include <cstdio>
#include <string>

namespace flctune::apps::number_text {

inline std::string Fmt(const char* format, double v) {
  if (std::isnan(v)) return "n/a";
  char buf[64];
  std::snprintf(buf, sizeof buf, format, v);
  return buf;
}

}  // namespace flctune::apps::number_text
