#include "flctune/sim/geometry.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include "ray_kernels.hpp"

namespace flctune::sim {
using kernels::kInf;

ObstaclePath::ObstaclePath(const Obstacle& obstacle) {
  if (!obstacle.moving()) throw std::invalid_argument("ObstaclePath: obstacle has < 2 waypoints or speed <= 0");
  points_ = obstacle.waypoints;
  loop_ = obstacle.loop;
  if (loop_) points_.push_back(points_.front());
  speed_mps_ = obstacle.speed_mps;
  cumulative_.resize(points_.size(), 0.0);
  for (std::size_t i = 1; i < points_.size(); ++i) {
    cumulative_[i] = cumulative_[i - 1] + std::hypot(points_[i].x_m - points_[i - 1].x_m,
                                                     points_[i].y_m - points_[i - 1].y_m);
  }
  path_m_ = cumulative_.back();
  if (!(path_m_ > 0.0)) throw std::invalid_argument("ObstaclePath: waypoints have zero total length");
  cycle_m_ = loop_ ? path_m_ : 2.0 * path_m_;
}

Vec2 ObstaclePath::PositionAt(double t_s) const {
  if (points_.empty()) return {};
  double s = std::fmod(std::max(0.0, t_s) * speed_mps_, cycle_m_);
  if (!loop_ && s > path_m_) s = cycle_m_ - s;  // on the way back
  // Few waypoints: a linear scan is faster than a binary search.
  std::size_t i = 1;
  while (i + 1 < cumulative_.size() && cumulative_[i] < s) ++i;
  const double seg = cumulative_[i] - cumulative_[i - 1];
  const double u = seg > 0.0 ? (s - cumulative_[i - 1]) / seg : 0.0;
  return {points_[i - 1].x_m + u * (points_[i].x_m - points_[i - 1].x_m),
          points_[i - 1].y_m + u * (points_[i].y_m - points_[i - 1].y_m)};
}

RayScene::RayScene(const Scenario& scenario) {
  // The static part: the scenario's shared one when it still describes these
  // obstacles, else our own (which also validates every size).
  if (scenario.static_scene != nullptr && scenario.static_scene->fingerprint() == StaticScene::Fingerprint(scenario)) {
    static_ = scenario.static_scene;
  } else {
    static_ = std::make_shared<const StaticScene>(scenario);
  }
  for (std::size_t i = 0; i < scenario.obstacles.size(); ++i) {
    const Obstacle& o = scenario.obstacles[i];
    // A moving wall segment is not supported by the generators; it stays static.
    if (!o.moving() || o.shape == Obstacle::Shape::kSegment) continue;
    const Vec2 centre = o.waypoints.front();
    if (o.shape == Obstacle::Shape::kCircle) {
      kernels::CheckSize(o.radius_m, "radius_m", i);
      moving_.push_back({Kind::kCircle, circles_.size(), ObstaclePath(o)});
      circles_.cx.push_back(static_cast<float>(centre.x_m));
      circles_.cy.push_back(static_cast<float>(centre.y_m));
      circles_.r.push_back(static_cast<float>(o.radius_m));
    } else {
      kernels::CheckSize(o.half_width_m, "half_width_m", i);
      kernels::CheckSize(o.half_height_m, "half_height_m", i);
      moving_.push_back({Kind::kBox, boxes_.size(), ObstaclePath(o)});
      boxes_.cx.push_back(static_cast<float>(centre.x_m));
      boxes_.cy.push_back(static_cast<float>(centre.y_m));
      boxes_.c.push_back(static_cast<float>(std::cos(o.pose.yaw_rad)));
      boxes_.s.push_back(static_cast<float>(std::sin(o.pose.yaw_rad)));
      boxes_.hw.push_back(static_cast<float>(o.half_width_m));
      boxes_.hh.push_back(static_cast<float>(o.half_height_m));
    }
  }
  moving_now_.resize(moving_.size());
  SetTime(0.0);
}

void RayScene::SetTime(double t_s) {
  for (std::size_t k = 0; k < moving_.size(); ++k) {
    const Vec2 p = moving_[k].path.PositionAt(t_s);
    moving_now_[k] = p;
    if (moving_[k].kind == Kind::kCircle) {
      circles_.cx[moving_[k].slot] = static_cast<float>(p.x_m);
      circles_.cy[moving_[k].slot] = static_cast<float>(p.y_m);
    } else {
      boxes_.cx[moving_[k].slot] = static_cast<float>(p.x_m);
      boxes_.cy[moving_[k].slot] = static_cast<float>(p.y_m);
    }
  }
}

float RayScene::CastRay(float ox, float oy, float dx, float dy, float max_t) const {
  // Static and moving candidates are disjoint sets; the min over both is the
  // min over all, whatever the order (ray_kernels.hpp).
  float best = static_ ? static_->CastRay(ox, oy, dx, dy, max_t) : kInf;
  if (!moving_.empty()) {
    best = kernels::CastCircles(circles_.cx.data(), circles_.cy.data(), circles_.r.data(), circles_.size(), ox, oy,
                                dx, dy, best);
    best = kernels::CastBoxes(boxes_.cx.data(), boxes_.cy.data(), boxes_.c.data(), boxes_.s.data(), boxes_.hw.data(),
                              boxes_.hh.data(), boxes_.size(), ox, oy, dx, dy, best);
  }
  return best <= max_t ? best : kInf;
}

float RayScene::Distance(float px, float py) const {
  float best = static_ ? static_->Distance(px, py) : kInf;
  if (!moving_.empty()) {
    best = kernels::DistanceCircles(circles_.cx.data(), circles_.cy.data(), circles_.r.data(), circles_.size(), px,
                                    py, best);
    best = kernels::DistanceBoxes(boxes_.cx.data(), boxes_.cy.data(), boxes_.c.data(), boxes_.s.data(),
                                  boxes_.hw.data(), boxes_.hh.data(), boxes_.size(), px, py, best);
  }
  return best;
}

}  // namespace flctune::sim
