// Numbers as text, exactly: base/numbers.hpp (FormatNumber, ParseNumber),
// under core's names for the rule-set formats.
#pragma once

#include "flctune/base/numbers.hpp"

namespace flctune::core {

using base::FormatNumber;
using base::ParseNumber;

}  // namespace flctune::core
