// The C text of the helpers NAME.c needs (export_c.cpp): fuzzylite's
// tolerant comparisons and one function per membership kind, each a
// line-by-line port of membership.hpp (same operations, same order).
#pragma once

#include <string>

#include "flctune/core/engine.hpp"

namespace flctune::core::c_runtime {

// The static inline helpers (fl_eq, fl_lt, fl_gt, fl_le, fl_ge, fl_min,
// fl_square, fl_bound) that `code` calls, directly or through another
// helper, and no others: clang's -Wunused-function (in -Wall) flags an
// unused static inline function of a .c file, and users build the export
// with -Werror. "" when `code` calls none.
std::string HelpersFor(const std::string& code);

// The C function of `kind` ("static double fl_triangle(double x, ...)"),
// nullptr when the export does not support it (Discrete, Linear).
const char* MembershipFunction(TermKind kind);
// Its name ("fl_triangle"), or nullptr.
const char* MembershipName(TermKind kind);

// "Triangle", "AlgebraicProduct", ... for messages.
const char* KindName(TermKind kind);

}  // namespace flctune::core::c_runtime
