// Private: the memetic driver with extra per-generation hooks (the island
// model adds migration and the collective stop agreement to it).
#pragma once

#include <optional>

#include "common.hpp"
#include "flctune/optimizers/memetic.hpp"

namespace flctune::opt::internal {

// A kFailure Summary when `method` cannot continue `state` (a GA method for
// a GaState, a PSO method for a PsoState); nothing when it can.
std::optional<Summary> CheckMethodFor(const GaState& state, Method method);
std::optional<Summary> CheckMethodFor(const PsoState& state, Method method);

Summary OptimizeWithHooks(Problem& problem, GaState& state, const MemeticOptions& options, const Observer& observer,
                          const DriveHooks<GaState>& hooks);
Summary OptimizeWithHooks(Problem& problem, PsoState& state, const MemeticOptions& options, const Observer& observer,
                          const DriveHooks<PsoState>& hooks);

}  // namespace flctune::opt::internal
