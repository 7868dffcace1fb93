// The C text of the helpers NAME.c needs (export_c.cpp): fuzzylite's
// tolerant comparisons and one function per membership kind, each a
// line-by-line port of membership.hpp (same operations, same order).
#pragma once

#include <string>

#include "flctune/core/engine.hpp"

namespace flctune::core::c_runtime {

// fl_eq, fl_lt, fl_gt, fl_le, fl_ge, fl_min, fl_max, fl_bound (static inline).
extern const char* const kComparisons;

// The C function of `kind` ("static double fl_triangle(double x, ...)"),
// nullptr when the export does not support it (Discrete, Linear).
const char* MembershipFunction(TermKind kind);
// Its name ("fl_triangle"), or nullptr.
const char* MembershipName(TermKind kind);

// "Triangle", "AlgebraicProduct", ... for messages.
const char* KindName(TermKind kind);

}  // namespace flctune::core::c_runtime
