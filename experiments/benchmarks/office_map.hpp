// A generated office floor for the rollout benchmark's large-map figures: a
// ROS map_server map (PGM + YAML) of 50 m x 50 m at 0.05 m/cell, written to
// a folder and loaded through LoadScenarioSet like any shared map.
//
// Layout: outer walls; three corridors 2 m wide each way (centre lines
// x, y = 12.5, 25, 37.5 m); each of the 16 blocks between them split into
// 2 x 2 rooms by 0.15 m walls; one 1 m door per room side that faces a
// corridor and one in every wall between two rooms; desks in the room
// corners, a cylinder per room, bins along the corridors; then SLAM-like
// ragged wall edges (seeded), which is what makes a real map import as
// thousands of boxes (the shared office map in issue 18: 4,788).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "flctune/sim/scenario.hpp"

namespace flctune::bench {

struct OfficeTask {
  sim::Pose2 start;
  sim::Vec2 goal;
};

struct OfficeMap {
  std::string yaml_path;  // the map_server YAML
  std::string set_path;   // a scenario-set TOML with one [[map]] entry per task
  std::vector<OfficeTask> tasks;
};

// Writes office.pgm, office.yaml and office_set.toml into `folder` (which
// must exist). Deterministic for a given seed. Throws std::runtime_error when
// a file cannot be written.
OfficeMap WriteOfficeMap(const std::string& folder, std::uint64_t seed = 1);

}  // namespace flctune::bench
