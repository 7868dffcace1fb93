// ParseError lives in base (flctune/base/error.hpp); this header keeps the
// old include path working.
#pragma once

#include "flctune/base/error.hpp"
