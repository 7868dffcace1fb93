// Private: the memetic driver with extra per-generation hooks (the island
// model adds migration and the collective stop agreement to it).
#pragma once

#include <optional>

#include "common.hpp"
#include "flctune/optimizers/memetic.hpp"

namespace flctune::opt::internal {

// A kFailure Summary when `method` cannot continue `state` (its global
// algorithm's state format is not the state's); nothing when it can.
std::optional<Summary> CheckMethodFor(const PopulationState& state, Method method);

Summary OptimizeWithHooks(Problem& problem, PopulationState& state, const MemeticOptions& options,
                          const Observer& observer, const DriveHooks<PopulationState>& hooks);

}  // namespace flctune::opt::internal
