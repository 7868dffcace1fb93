#include "flctune/sim/world.hpp"

#include <box2d/box2d.h>

#include <algorithm>
#include <cmath>
#include <mutex>
#include <sstream>
#include <stdexcept>
#include <vector>

#include "flctune/sim/robot_config.hpp"

namespace flctune::sim {
namespace {

// Box2D 2.4 fills its contact-function table lazily on the first contact
// (b2Contact::s_initialized); two worlds stepping concurrently would race on
// it. Build one contact single-threaded before any episode.
void InitializeBox2DOnce() {
  static std::once_flag once;
  std::call_once(once, [] {
    b2World w(b2Vec2(0.0f, 0.0f));
    b2BodyDef sd;
    b2Body* ground = w.CreateBody(&sd);
    b2PolygonShape box;
    box.SetAsBox(1.0f, 1.0f);
    ground->CreateFixture(&box, 0.0f);
    b2BodyDef dd;
    dd.type = b2_dynamicBody;
    dd.position.Set(0.5f, 0.0f);
    b2Body* ball = w.CreateBody(&dd);
    b2CircleShape c;
    c.m_radius = 0.5f;
    ball->CreateFixture(&c, 1.0f);
    w.Step(1.0f / 60.0f, 1, 1);
  });
}

// One obstacle as a fixture of `body`, centred at `centre` with `angle`
// (the obstacle's own pose for the static body, zero for a kinematic one).
void AddFixture(b2Body* body, const Obstacle& o, const b2Vec2& centre, float angle) {
  switch (o.shape) {
    case Obstacle::Shape::kCircle: {
      b2CircleShape c;
      c.m_radius = static_cast<float>(o.radius_m);
      c.m_p = centre;
      body->CreateFixture(&c, 0.0f);
      break;
    }
    case Obstacle::Shape::kBox: {
      b2PolygonShape p;
      p.SetAsBox(static_cast<float>(std::max(o.half_width_m, 0.005)), static_cast<float>(std::max(o.half_height_m, 0.005)),
                 centre, angle);
      body->CreateFixture(&p, 0.0f);
      break;
    }
    case Obstacle::Shape::kSegment: {
      const b2Vec2 a(static_cast<float>(o.a.x_m), static_cast<float>(o.a.y_m));
      const b2Vec2 b(static_cast<float>(o.b.x_m), static_cast<float>(o.b.y_m));
      if (b2DistanceSquared(a, b) < 1e-8f) break;  // degenerate: no Box2D edge
      b2EdgeShape e;
      e.SetTwoSided(a, b);
      body->CreateFixture(&e, 0.0f);
      break;
    }
  }
}

void AddStaticFixture(b2Body* ground, const Obstacle& o) {
  AddFixture(ground, o, b2Vec2(static_cast<float>(o.pose.x_m), static_cast<float>(o.pose.y_m)),
             static_cast<float>(o.pose.yaw_rad));
}

// Lazy static fixtures: re-query once a robot has moved this far [m] from
// the centre of its last query (the query box grows by the same amount).
constexpr double kRequery_m = 0.5;

}  // namespace

std::optional<std::string> Validate(const WorldDef& d) { return WorldSchema().Validate(d); }

struct World::Impl {
  struct Robot {
    RobotDef def;
    b2Body* body = nullptr;  // owned by the b2World
    Pose2 pose;              // exact (double) pose
    Twist command;
    Twist twist;
    std::uint16_t generation = 0;
    bool alive = false;
    bool statics_queried = false;  // lazy fixtures: statics_at is valid
    Pose2 statics_at;              // centre of the last static-fixture query
  };
  struct Mover {
    b2Body* body = nullptr;  // owned by the b2World
    ObstaclePath path;
  };

  WorldDef def;
  b2World world{b2Vec2(0.0f, 0.0f)};
  RayScene scene;
  std::vector<Mover> movers;
  std::vector<Robot> robots;
  double time_s = 0.0;
  long long steps = 0;
  bool box2d_stale = false;  // bodies not at their exact poses (steps were skipped)
  // Lazy static fixtures (large scenes): the static body, which static
  // obstacles (StaticScene ids) are fixtures already, and a query buffer.
  bool lazy_statics = false;
  b2Body* ground = nullptr;
  std::vector<std::uint8_t> static_added;
  std::vector<std::uint32_t> query_ids;

  // Makes fixtures of the static obstacles near each robot (see WorldDef).
  void AddStaticsNearRobots() {
    const StaticScene& statics = *scene.static_scene();
    for (Robot& r : robots) {
      if (!r.alive) continue;
      if (r.statics_queried && std::hypot(r.pose.x_m - r.statics_at.x_m, r.pose.y_m - r.statics_at.y_m) <= kRequery_m) {
        continue;
      }
      const double half = r.def.radius_m + def.static_fixture_reach_m + kRequery_m;
      query_ids.clear();
      statics.Query(r.pose.x_m - half, r.pose.y_m - half, r.pose.x_m + half, r.pose.y_m + half, &query_ids);
      for (std::uint32_t id : query_ids) {
        if (static_added[id]) continue;
        static_added[id] = 1;
        AddStaticFixture(ground, statics.obstacles()[id]);
      }
      r.statics_queried = true;
      r.statics_at = r.pose;
    }
  }

  Robot& Get(RobotId id) {
    if (!IsValid(id)) throw std::invalid_argument("World: stale or null RobotId");
    return robots[id.index1 - 1u];
  }
  const Robot& Get(RobotId id) const { return const_cast<Impl*>(this)->Get(id); }
  bool IsValid(RobotId id) const {
    return id.index1 >= 1 && id.index1 <= robots.size() && robots[id.index1 - 1u].alive &&
           robots[id.index1 - 1u].generation == id.generation;
  }
};

World::World(const Scenario& scenario, const WorldDef& def) : impl_(std::make_unique<Impl>()) {
  if (auto err = Validate(def)) throw std::invalid_argument(*err);
  InitializeBox2DOnce();
  impl_->def = def;
  impl_->scene = RayScene(scenario);  // validates sizes
  b2World& w = impl_->world;
  w.SetAllowSleeping(false);
  w.SetContinuousPhysics(true);

  b2BodyDef ground_def;
  ground_def.type = b2_staticBody;
  b2Body* ground = w.CreateBody(&ground_def);
  impl_->ground = ground;
  const StaticScene& statics = *impl_->scene.static_scene();
  impl_->lazy_statics = statics.has_grid() && def.static_fixture_reach_m > 0.0;
  if (impl_->lazy_statics) impl_->static_added.assign(statics.obstacles().size(), 0);
  for (const Obstacle& o : scenario.obstacles) {
    const bool moving = o.moving() && o.shape != Obstacle::Shape::kSegment;
    if (!moving) {
      if (!impl_->lazy_statics) AddStaticFixture(ground, o);
      continue;
    }
    b2BodyDef kd;
    kd.type = b2_kinematicBody;
    kd.position.Set(static_cast<float>(o.waypoints.front().x_m), static_cast<float>(o.waypoints.front().y_m));
    kd.angle = static_cast<float>(o.pose.yaw_rad);
    b2Body* body = w.CreateBody(&kd);
    impl_->movers.push_back({body, ObstaclePath(o)});
    AddFixture(body, o, b2Vec2(0.0f, 0.0f), 0.0f);
  }
}

World::~World() = default;
World::World(World&&) noexcept = default;
World& World::operator=(World&&) noexcept = default;

RobotId World::CreateRobot(const RobotDef& def, const Pose2& pose) {
  if (auto err = Validate(def)) throw std::invalid_argument(*err);
  if (impl_->robots.size() >= 65535) throw std::invalid_argument("World: too many robots");
  b2BodyDef bd;
  bd.type = b2_dynamicBody;
  bd.position.Set(static_cast<float>(pose.x_m), static_cast<float>(pose.y_m));
  bd.angle = static_cast<float>(pose.yaw_rad);
  bd.allowSleep = false;
  bd.fixedRotation = false;
  b2Body* body = impl_->world.CreateBody(&bd);
  b2CircleShape c;
  c.m_radius = static_cast<float>(def.radius_m);
  const double area = 3.141592653589793 * def.radius_m * def.radius_m;
  b2FixtureDef fd;
  fd.shape = &c;
  fd.density = static_cast<float>(def.mass_kg / area);
  fd.friction = 0.0f;
  body->CreateFixture(&fd);

  Impl::Robot r;
  r.def = def;
  r.body = body;
  r.pose = pose;
  r.alive = true;
  // Reuse a dead slot (its generation moves on) or append.
  for (std::size_t i = 0; i < impl_->robots.size(); ++i) {
    if (!impl_->robots[i].alive) {
      r.generation = static_cast<std::uint16_t>(impl_->robots[i].generation + 1u);
      impl_->robots[i] = r;
      return {static_cast<std::uint16_t>(i + 1), r.generation};
    }
  }
  impl_->robots.push_back(r);
  return {static_cast<std::uint16_t>(impl_->robots.size()), 0};
}

void World::DestroyRobot(RobotId id) {
  Impl::Robot& r = impl_->Get(id);
  impl_->world.DestroyBody(r.body);
  r.body = nullptr;
  r.alive = false;
}

bool World::IsValid(RobotId id) const { return impl_->IsValid(id); }

void World::SetCommand(RobotId id, const Twist& command) { impl_->Get(id).command = command; }

void World::Step(double dt_s) {
  if (!(dt_s > 0.0)) throw std::invalid_argument("World::Step: dt_s must be > 0");
  Impl& m = *impl_;
  const double inv = 1.0 / dt_s;
  const double t_next = m.time_s + dt_s;
  // Contact gate: is any robot near an obstacle now?
  bool near = m.def.contact_gate_m <= 0.0;
  for (const Impl::Robot& r : m.robots) {
    if (near) break;
    if (r.alive) {
      const float d = m.scene.Distance(static_cast<float>(r.pose.x_m), static_cast<float>(r.pose.y_m));
      near = static_cast<double>(d) - r.def.radius_m < m.def.contact_gate_m;
    }
  }
  if (near && m.box2d_stale) {
    // Re-place every body at its exact pose before stepping again.
    for (Impl::Robot& r : m.robots) {
      if (r.alive) {
        r.body->SetTransform(b2Vec2(static_cast<float>(r.pose.x_m), static_cast<float>(r.pose.y_m)),
                             static_cast<float>(r.pose.yaw_rad));
      }
    }
    for (Impl::Mover& mv : m.movers) {
      const Vec2 p = mv.path.PositionAt(m.time_s);
      mv.body->SetTransform(b2Vec2(static_cast<float>(p.x_m), static_cast<float>(p.y_m)), mv.body->GetAngle());
    }
    m.box2d_stale = false;
  }
  if (near && m.lazy_statics) m.AddStaticsNearRobots();
  for (Impl::Robot& r : m.robots) {
    if (!r.alive) continue;
    r.twist = StepDrive(r.twist, r.command, r.def, dt_s);
    const PoseDelta d = ArcDelta(r.pose.yaw_rad, r.twist, dt_s);
    r.pose.x_m += d.dx_m;
    r.pose.y_m += d.dy_m;
    r.pose.yaw_rad += d.dyaw_rad;
    if (!near) continue;
    // Chord from Box2D's (single precision) position to the exact target.
    const b2Vec2 p = r.body->GetPosition();
    r.body->SetLinearVelocity(b2Vec2(static_cast<float>((r.pose.x_m - p.x) * inv), static_cast<float>((r.pose.y_m - p.y) * inv)));
    r.body->SetAngularVelocity(static_cast<float>((r.pose.yaw_rad - r.body->GetAngle()) * inv));
  }
  if (near) {
    for (Impl::Mover& mv : m.movers) {
      const Vec2 target = mv.path.PositionAt(t_next);
      const b2Vec2 p = mv.body->GetPosition();
      mv.body->SetLinearVelocity(b2Vec2(static_cast<float>((target.x_m - p.x) * inv), static_cast<float>((target.y_m - p.y) * inv)));
    }
    m.world.Step(static_cast<float>(dt_s), m.def.velocity_iterations, m.def.position_iterations);
  } else {
    m.box2d_stale = true;
  }
  ++m.steps;
  m.time_s = t_next;
  m.scene.SetTime(m.time_s);
}

bool World::HasContact(RobotId id) const {
  const Impl::Robot& r = impl_->Get(id);
  if (impl_->box2d_stale) return false;  // the last step was gated off: nothing near
  for (const b2ContactEdge* e = r.body->GetContactList(); e != nullptr; e = e->next) {
    if (e->contact->IsTouching()) return true;
  }
  return false;
}

Pose2 World::GetPose(RobotId id) const { return impl_->Get(id).pose; }
Twist World::GetTwist(RobotId id) const { return impl_->Get(id).twist; }

std::size_t World::static_fixture_count() const {
  const Impl& m = *impl_;
  if (!m.lazy_statics) return m.scene.static_scene()->obstacles().size();
  return static_cast<std::size_t>(std::count(m.static_added.begin(), m.static_added.end(), std::uint8_t{1}));
}

double World::time_s() const { return impl_->time_s; }
const RayScene& World::scene() const { return impl_->scene; }
const WorldDef& World::def() const { return impl_->def; }

}  // namespace flctune::sim
