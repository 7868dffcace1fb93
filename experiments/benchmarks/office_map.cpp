#include "office_map.hpp"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <random>
#include <sstream>
#include <stdexcept>

namespace flctune::bench {
namespace {

constexpr double kRes = 0.05;   // m per cell
constexpr int kSize = 1000;     // cells per side: 50 m
constexpr double kWall = 0.15;  // interior wall thickness [m]
constexpr double kDoor = 1.0;   // door width [m]
const double kCorridors[] = {12.5, 25.0, 37.5};  // centre lines, both axes
constexpr double kHalfCorridor = 1.0;

class Raster {
 public:
  Raster() : occ_(static_cast<std::size_t>(kSize) * kSize, 0) {}
  // Sets the cells whose centres lie in [x0, x1] x [y0, y1] (metres, y up).
  void Fill(double x0, double y0, double x1, double y1, std::uint8_t v) {
    const int c0 = std::max(0, static_cast<int>(std::ceil(x0 / kRes - 0.5)));
    const int c1 = std::min(kSize - 1, static_cast<int>(std::floor(x1 / kRes - 0.5)));
    const int r0 = std::max(0, static_cast<int>(std::ceil(y0 / kRes - 0.5)));
    const int r1 = std::min(kSize - 1, static_cast<int>(std::floor(y1 / kRes - 0.5)));
    for (int r = r0; r <= r1; ++r) {
      for (int c = c0; c <= c1; ++c) At(c, r) = v;
    }
  }
  std::uint8_t& At(int c, int r) { return occ_[static_cast<std::size_t>(r) * kSize + c]; }  // r = 0 at y = 0
  std::vector<std::uint8_t>& cells() { return occ_; }

 private:
  std::vector<std::uint8_t> occ_;
};

void Write(const std::string& path, const std::string& bytes) {
  std::ofstream out(path, std::ios::binary);
  out << bytes;
  if (!out) throw std::runtime_error("cannot write " + path);
}

}  // namespace

OfficeMap WriteOfficeMap(const std::string& folder, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  Raster map;
  const double size = kSize * kRes;
  // Outer walls, 0.2 m.
  map.Fill(0, 0, size, 0.2, 1);
  map.Fill(0, size - 0.2, size, size, 1);
  map.Fill(0, 0, 0.2, size, 1);
  map.Fill(size - 0.2, 0, size, size, 1);
  // Block edges: the outer wall or a corridor side.
  std::vector<double> edges{0.2};
  for (double c : kCorridors) {
    edges.push_back(c - kHalfCorridor);
    edges.push_back(c + kHalfCorridor);
  }
  edges.push_back(size - 0.2);
  OfficeMap out;
  std::vector<sim::Vec2> rooms;
  for (std::size_t bi = 0; bi + 1 < edges.size(); bi += 2) {
    for (std::size_t bj = 0; bj + 1 < edges.size(); bj += 2) {
      const double x0 = edges[bi], x1 = edges[bi + 1], y0 = edges[bj], y1 = edges[bj + 1];
      const double xm = 0.5 * (x0 + x1), ym = 0.5 * (y0 + y1);
      // Walls on the corridor sides (the outer wall is there already) and between the rooms.
      if (bi > 0) map.Fill(x0, y0, x0 + kWall, y1, 1);
      if (bi + 2 < edges.size()) map.Fill(x1 - kWall, y0, x1, y1, 1);
      if (bj > 0) map.Fill(x0, y0, x1, y0 + kWall, 1);
      if (bj + 2 < edges.size()) map.Fill(x0, y1 - kWall, x1, y1, 1);
      map.Fill(xm - 0.5 * kWall, y0, xm + 0.5 * kWall, y1, 1);
      map.Fill(x0, ym - 0.5 * kWall, x1, ym + 0.5 * kWall, 1);
      // Doors: every room side on a corridor, and the middle of every inner wall half.
      const double rx[2] = {0.5 * (x0 + xm), 0.5 * (xm + x1)}, ry[2] = {0.5 * (y0 + ym), 0.5 * (ym + y1)};
      for (int k = 0; k < 2; ++k) {
        if (bi > 0) map.Fill(x0 - 0.01, ry[k] - 0.5 * kDoor, x0 + kWall + 0.01, ry[k] + 0.5 * kDoor, 0);
        if (bi + 2 < edges.size()) map.Fill(x1 - kWall - 0.01, ry[k] - 0.5 * kDoor, x1 + 0.01, ry[k] + 0.5 * kDoor, 0);
        if (bj > 0) map.Fill(rx[k] - 0.5 * kDoor, y0 - 0.01, rx[k] + 0.5 * kDoor, y0 + kWall + 0.01, 0);
        if (bj + 2 < edges.size()) map.Fill(rx[k] - 0.5 * kDoor, y1 - kWall - 0.01, rx[k] + 0.5 * kDoor, y1 + 0.01, 0);
        map.Fill(xm - kWall, ry[k] - 0.5 * kDoor, xm + kWall, ry[k] + 0.5 * kDoor, 0);
        map.Fill(rx[k] - 0.5 * kDoor, ym - kWall, rx[k] + 0.5 * kDoor, ym + kWall, 0);
      }
      // Furniture: a desk in each room corner (1.2 x 0.6 m, 0.3 m off the
      // walls), and a cylinder (a plant, 0.2-0.35 m radius) off the centre.
      for (int a = 0; a < 2; ++a) {
        for (int b = 0; b < 2; ++b) {
          const double lx = a ? xm : x0, hx = a ? x1 : xm, ly = b ? ym : y0, hy = b ? y1 : ym;
          for (int cx = 0; cx < 2; ++cx) {
            for (int cy = 0; cy < 2; ++cy) {
              if (unit(rng) < 0.25) continue;  // some corners are empty
              const double dx0 = cx ? hx - 0.4 - 1.2 : lx + 0.4, dy0 = cy ? hy - 0.4 - 0.6 : ly + 0.4;
              map.Fill(dx0, dy0, dx0 + 1.2, dy0 + 0.6, 1);
            }
          }
          const double px = 0.5 * (lx + hx) + (unit(rng) < 0.5 ? -1.0 : 1.0) * (1.0 + 0.3 * unit(rng));
          const double py = 0.5 * (ly + hy) + (unit(rng) - 0.5);
          const double pr = 0.2 + 0.15 * unit(rng);
          for (int r = static_cast<int>((py - pr) / kRes); r <= static_cast<int>((py + pr) / kRes); ++r) {
            for (int c = static_cast<int>((px - pr) / kRes); c <= static_cast<int>((px + pr) / kRes); ++c) {
              if (std::hypot((c + 0.5) * kRes - px, (r + 0.5) * kRes - py) <= pr) map.At(c, r) = 1;
            }
          }
          rooms.push_back({0.5 * (lx + hx), 0.5 * (ly + hy)});
        }
      }
    }
  }
  // Bins along the corridor walls (0.4 x 0.4 m), every few metres, on alternating sides.
  for (double c : kCorridors) {
    for (double s = 3.0; s < size - 3.0; s += 4.0 + 3.0 * unit(rng)) {
      const double side = unit(rng) < 0.5 ? -1.0 : 1.0;
      const double off = c + side * (kHalfCorridor - 0.25);
      if (std::fabs(std::fmod(s, 12.5) - 6.25) > 5.0) continue;  // keep the crossings clear
      map.Fill(s - 0.2, off - 0.2, s + 0.2, off + 0.2, 1);   // along a horizontal corridor
      map.Fill(off - 0.2, s - 0.2, off + 0.2, s + 0.2, 1);   // along a vertical one
    }
  }
  // SLAM-like ragged edges: wall-boundary cells drop out, free cells next to
  // walls turn occupied (each with a small probability).
  std::vector<std::uint8_t> ragged = map.cells();
  for (int r = 1; r + 1 < kSize; ++r) {
    for (int c = 1; c + 1 < kSize; ++c) {
      const std::uint8_t v = map.At(c, r);
      const bool edge = map.At(c - 1, r) != v || map.At(c + 1, r) != v || map.At(c, r - 1) != v || map.At(c, r + 1) != v;
      if (!edge) continue;
      const double u = unit(rng);
      if (v && u < 0.036) ragged[static_cast<std::size_t>(r) * kSize + c] = 0;
      if (!v && u < 0.028) ragged[static_cast<std::size_t>(r) * kSize + c] = 1;
    }
  }
  // PGM: row 0 is the top (y = 50 m); occupied 0, free 254.
  std::ostringstream pgm;
  pgm << "P5\n# flctune-bench office floor, seed " << seed << "\n" << kSize << " " << kSize << "\n255\n";
  for (int r = kSize - 1; r >= 0; --r) {
    for (int c = 0; c < kSize; ++c) pgm.put(static_cast<char>(ragged[static_cast<std::size_t>(r) * kSize + c] ? 0 : 254));
  }
  Write(folder + "/office.pgm", pgm.str());
  out.yaml_path = folder + "/office.yaml";
  Write(out.yaml_path,
        "image: office.pgm\nresolution: 0.05\norigin: [0.0, 0.0, 0.0]\nnegate: 0\noccupied_thresh: 0.65\n"
        "free_thresh: 0.196\n");

  // Tasks: along corridors (with and without a turn), room to corridor, room
  // to the next room through the inner door.
  const auto task = [&](double sx, double sy, double gx, double gy) {
    out.tasks.push_back({{sx, sy, std::atan2(gy - sy, gx - sx)}, {gx, gy}});
  };
  task(3, 12.5, 23, 12.5);
  task(27, 25, 47, 25);
  task(25, 3, 25, 23);
  task(37.5, 27, 37.5, 47);
  task(3, 25, 12.5, 40);
  task(12.5, 3, 30, 12.5);
  task(40, 37.5, 25, 30);
  task(47, 12.5, 37.5, 3);
  for (std::size_t k = 0; k < rooms.size(); k += 9) {  // 8 rooms: to a corridor point 6-8 m away
    const sim::Vec2 r = rooms[k];
    double best = 1e9, gx = 0, gy = 0;
    for (double c : kCorridors) {
      for (int axis = 0; axis < 2; ++axis) {
        const double x = axis ? r.x_m : c, y = axis ? c : r.y_m;
        const double d = std::hypot(x - r.x_m, y - r.y_m);
        if (d < best) best = d, gx = x, gy = y;
      }
    }
    const double along = (gx == r.x_m ? r.x_m : r.y_m) < 25.0 ? 4.0 : -4.0;  // stay inside the floor
    task(r.x_m, r.y_m, gx + (gx == r.x_m ? along : 0.0), gy + (gy == r.y_m ? along : 0.0));
  }
  std::ostringstream set;
  set << "# flctune-bench office floor: 50 x 50 m, rooms and corridors (office_map.hpp)\n"
      << "description = \"generated office floor, " << out.tasks.size() << " tasks\"\n";
  for (std::size_t k = 0; k < out.tasks.size(); ++k) {
    const OfficeTask& t = out.tasks[k];
    set << "\n[[map]]\nname = \"office/" << k << "\"\npath = \"office.yaml\"\n"
        << "start = [" << t.start.x_m << ", " << t.start.y_m << ", " << t.start.yaw_rad << "]\n"
        << "goal = [" << t.goal.x_m << ", " << t.goal.y_m << "]\ntimeout_s = 90.0\n";
  }
  out.set_path = folder + "/office_set.toml";
  Write(out.set_path, set.str());
  return out;
}

}  // namespace flctune::bench
