// Private: the memetic driver with extra per-generation hooks (the island
// model adds migration and the collective stop agreement to it).
#pragma once

#include "common.hpp"
#include "flctune/optimizers/memetic.hpp"

namespace flctune::opt::internal {

Summary OptimizeWithHooks(Problem& problem, GaState& state, const MemeticOptions& options, const Observer& observer,
                          const DriveHooks<GaState>& hooks);
Summary OptimizeWithHooks(Problem& problem, PsoState& state, const MemeticOptions& options, const Observer& observer,
                          const DriveHooks<PsoState>& hooks);

}  // namespace flctune::opt::internal
