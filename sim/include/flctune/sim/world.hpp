// One physics world per episode: Box2D 2.4 behind a PIMPL, with the shape of
// the Box2D v3 API (plain defs, ids with generations, an explicit fixed step).
//
//   World world(scenario, WorldDef{});           // zero gravity; obstacles copied in
//   RobotId id = world.CreateRobot(RobotDef{}, scenario.start);
//   world.SetCommand(id, {v, w});                 // held until changed
//   world.Step(def.physics_dt_s);                 // caller owns the clock
//   world.HasContact(id)                          // bumper, valid until the next Step
//
// How the robot moves, and why: the robot is a DYNAMIC Box2D body (a
// kinematic body would get no contacts with static or kinematic obstacles),
// but it is not pushed by forces. Each Step first runs the drive model
// (robot.hpp: saturation, acceleration limits), integrates the exact arc in
// double precision, and then sets the body's velocity to the chord from its
// current Box2D position to that exact target, so Box2D's Euler step lands on
// the closed-form arc with no drift between the two. Forces, friction and
// inertia of a real base are not modelled: the Kobuki's velocity controller
// tracks commands within the acceleration limits, and a contact ends the
// episode anyway.
//
// Contact gating (WorldDef::contact_gate_m): far from every obstacle the
// b2World is not stepped at all; see the field.
//
// Obstacles: all static ones are fixtures of ONE static body (fewer bodies:
// cheaper broad phase and island building); each moving obstacle is a
// kinematic body whose velocity is set each step to follow ObstaclePath
// exactly. The analytic RayScene (geometry.hpp) is kept at the same time and
// used for rays and clearances.
//
// Large scenes (the static scene has a grid: maps, BARN; static_scene.hpp):
// static fixtures are created lazily, only near a robot
// (WorldDef::static_fixture_reach_m), so a World on a 5,000-box map holds the
// few dozen fixtures the robot came close to, not the map. Contacts are the
// same: Box2D pairs a robot with a static fixture only when their fattened
// tree AABBs overlap, and those reach < 0.7 m beyond the robot's bounding box
// (b2_aabbExtension 0.1 m for both, the robot's tree box kept up to 4 x that
// larger, plus 4 x one step's motion), so every fixture that could pair is
// already there (test World.LazyStaticFixturesChangeNothing). Static
// fixtures never collide with kinematic movers, so movers need none.
//
// Thread safety: a World is used by one thread at a time; different Worlds
// may step concurrently (Box2D's lazily built contact table is initialised
// once, single-threaded, by the first World constructed).
#pragma once

#include <cstdint>
#include <memory>
#include <optional>
#include <string>

#include "flctune/sim/geometry.hpp"
#include "flctune/sim/robot.hpp"
#include "flctune/sim/scenario.hpp"

namespace flctune::sim {

struct WorldDef {
  double physics_dt_s = 1.0 / 60.0;  // fixed step; (0, 0.1]
  // Box2D solver iterations. Only contacts use them, and a contact ends an
  // episode, so they matter for accuracy of pushes only; Box2D's defaults.
  int velocity_iterations = 8;       // [1, 100]
  int position_iterations = 3;       // [1, 100]
  // Box2D is stepped only while some robot is within contact_gate_m [m] of
  // an obstacle surface (analytic distance, geometry.hpp); farther away no
  // contact is possible within a step (the robot moves <= 1.2 cm and a mover
  // <= 1.7 cm per 1/60 s step), so the b2World::Step is skipped and the
  // bodies are re-placed (SetTransform) before the next real step. Contacts
  // are the same; the saving is Box2D's fixed per-step cost (its profiling
  // timers alone are ~15 % of a rollout). Exact as long as robot and
  // obstacle close in slower than contact_gate_m / physics_dt_s (6 m/s at
  // the defaults). <= 0: step Box2D every time.
  // [0, 10] or <= 0.
  double contact_gate_m = 0.1;
  // Large scenes only (see above): when Box2D is about to step, the static
  // obstacles whose bounding boxes come within static_fixture_reach_m [m] of
  // a robot's are made fixtures (re-checked after the robot moved 0.5 m).
  // >= 1 keeps contacts exact (Box2D pairs within 0.7 m); <= 0: every
  // static fixture at construction, as in small scenes. [1, 100] or <= 0.
  double static_fixture_reach_m = 1.0;
};

// "WorldDef::physics_dt_s = 0; must be in (0, 0.1]" for the first bad field, or nullopt.
std::optional<std::string> Validate(const WorldDef& def);

// A robot handle. index1 == 0 is the null id; a destroyed robot's id becomes
// stale (its generation no longer matches).
struct RobotId {
  std::uint16_t index1 = 0;
  std::uint16_t generation = 0;
};

class World {
 public:
  // Throws std::invalid_argument for a bad def or obstacle (negative size,
  // degenerate moving path).
  explicit World(const Scenario& scenario, const WorldDef& def = WorldDef{});
  ~World();
  World(World&&) noexcept;
  World& operator=(World&&) noexcept;
  World(const World&) = delete;
  World& operator=(const World&) = delete;

  // Throws std::invalid_argument for a bad RobotDef.
  RobotId CreateRobot(const RobotDef& def, const Pose2& pose);
  void DestroyRobot(RobotId id);
  bool IsValid(RobotId id) const;

  // The command (v, w) the drive model tracks from the next Step on.
  // Throws std::invalid_argument for a stale id (as do the getters).
  void SetCommand(RobotId id, const Twist& command);

  // Advances by dt_s (> 0; the episode always passes WorldDef::physics_dt_s).
  void Step(double dt_s);

  Pose2 GetPose(RobotId id) const;     // base centre, exact arc integration
  Twist GetTwist(RobotId id) const;    // actual velocities after the drive model
  // True when the robot touched an obstacle during the last Step (bumper).
  bool HasContact(RobotId id) const;

  // Static obstacles that are Box2D fixtures now (all of them in small
  // scenes; in large ones only those a robot came near).
  std::size_t static_fixture_count() const;

  double time_s() const;
  // Analytic geometry at time_s() (moving obstacles placed).
  const RayScene& scene() const;
  const WorldDef& def() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace flctune::sim
