// flctune-bench rollout [--json] [--repeats N] [--scenarios N (default 32)] [--controller FLL]
//                       [--map-dir DIR]
//
// Real-time factor (simulated seconds per wall-clock second) of the
// simulator on the scene room-50: a 10 x 10 m room, 50 static obstacles
// (boxes and cylinders, the room generator's mix) and 4 walls, seeds 0..N-1;
// and on a large map: a generated 50 x 50 m office floor (office_map.hpp,
// ~5,000 boxes after import), loaded through LoadScenarioSet like a shared
// map (imported once, one StaticScene shared by its 16 tasks).
//   rtf_bare   the bare loop, one core: per control step 20 noisy depth rays
//              (sectors included) + 2 Box2D steps with the drive model, a
//              constant command (an arc), no controller, no metrics; up to
//              30 s per scene, stopped at the first contact.
//   rtf_full   whole episodes, one core: RunEpisode with the paper's
//              hand-made fuzzy controller (configs/controllers/paper_handmade.fll)
//              and every metric; simulated time = sum of episode times.
//   full_over_bare = rtf_full / rtf_bare (1 = the controller and metrics are free)
//   rtf_memory, rtf_map, rtf_online  as rtf_full, with the rules inside the
//              navigation pipelines of configs/controllers/handmade_{memory,
//              map,online}.toml (obstacle memory; map / online guidance).
//   rtf_dwa    as rtf_full, with the DWA baseline (configs/controllers/dwa.toml:
//              memory + online guidance + ROS's dynamic window approach).
//   speedup_2_threads = wall(1 thread) / wall(2 threads) of the same RunBatch
//              of full episodes (OpenMP, dynamic schedule).
//   control_speedup_2_threads = the same ratio for a trivially parallel
//              arithmetic loop, measured alongside: the machine's share now.
//   cpu_2_threads_over_1 = process CPU time of that batch with 2 threads over
//              1 thread: the parallel overhead, measurable even on a loaded machine.
//   rtf_map_large  whole episodes, one core, the same controller, on the
//              office floor's 16 tasks (corridors, turns, room to corridor).
//   map_over_room  rtf_map_large / rtf_full, each repeat's ratio of its own
//              two measurements (same process, same minute), then the median.
//   map_world_kib  heap held by one World on the map after 30 s of the bare
//              loop's arc, max over the tasks (mallinfo2); _all_fixtures: the
//              same with WorldDef::static_fixture_reach_m = 0 (the old way).
//   --map-dir DIR keeps the generated office.pgm/.yaml and office_set.toml
//              there (for flctune eval); default: a temporary folder, removed.
// Each figure is the median over --repeats runs (default 5).
// The single-core RTFs divide by this thread's CPU time (CLOCK_THREAD_CPUTIME_ID),
// not wall time: the shared 2-core machine often runs > 10 processes, and
// wall time then measures the neighbours. The *_wall keys give the wall-time
// RTFs of the same runs; speedup_2_threads can only be wall time, so it is
// reported with the load average seen at the start.
#include <omp.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <memory>
#include <sstream>
#include <string>
#include <vector>
#include <ctime>
#include <cstdlib>
#include <filesystem>
#include <malloc.h>
#include <unistd.h>

#include <nlohmann/json.hpp>

#include "bench.hpp"
#include "office_map.hpp"
#include "flctune/apps/controller_file.hpp"
#include "flctune/control/fuzzy_controller.hpp"
#include "flctune/core/fll.hpp"
#include "flctune/core/navigation.hpp"
#include "flctune/sim/episode.hpp"
#include "flctune/sim/guidance.hpp"
#include "flctune/sim/generators.hpp"
#include "flctune/sim/scenario_set.hpp"
#include "flctune/sim/static_scene.hpp"
#include "flctune/sim/world.hpp"

namespace flctune::bench {
namespace {

using Clock = std::chrono::steady_clock;

double ThreadCpuSeconds() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

double ProcessCpuSeconds() {
  timespec ts{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

double LoadAverage() {
  double l[1] = {-1.0};
  return getloadavg(l, 1) == 1 ? l[0] : -1.0;
}

double Median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  const std::size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

std::string ReadText(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return {};
  std::ostringstream os;
  os << in.rdbuf();
  return os.str();
}

// The controller file: as given, else relative to the repository root seen
// from the binary (build*/bin/flctune-bench).
std::string FindController(const std::string& given) {
  if (!ReadText(given).empty()) return given;
  char exe[4096];
  const ssize_t n = ::readlink("/proc/self/exe", exe, sizeof exe - 1);
  if (n > 0) {
    exe[n] = '\0';
    std::string dir(exe);
    for (int up = 0; up < 3; ++up) dir = dir.substr(0, dir.find_last_of('/'));
    const std::string p = dir + "/" + given;
    if (!ReadText(p).empty()) return p;
  }
  return given;
}

// The bare loop of one scene: a constant command for up to `seconds` of
// simulated time, stopped at the first bumper contact as an episode would be
// (a robot pushed into an obstacle would otherwise measure Box2D's contact
// solver, not the loop).
double BareLoop(const sim::Scenario& s, double seconds, std::uint64_t seed, double* checksum) {
  sim::World world(s);
  const sim::RobotId id = world.CreateRobot(sim::RobotDef{}, s.start);
  sim::RangeSensor sensor(sim::SensorDef{});
  const int steps = static_cast<int>(seconds * 30.0);
  const double h = 1.0 / 60.0;
  world.SetCommand(id, {0.4, 0.3});
  double sum = 0.0;
  int k = 0;
  for (; k < steps; ++k) {
    Stream noise(StreamKey{seed, Purpose::kSensorNoise, 0, static_cast<std::uint64_t>(k), 0});
    const sim::SensorReading r = sensor.Read(world.scene(), world.GetPose(id), &noise);
    sum += std::isnan(r.obstacle_distance_m) ? 0.0 : r.obstacle_distance_m;
    world.Step(h);
    world.Step(h);
    if (world.HasContact(id)) break;
  }
  *checksum += sum;
  return (k + 1) / 30.0;
}

// Heap bytes held by one World on `s` (what each thread holds for its
// episode), measured with mallinfo2 after driving the bare loop's arc for
// up to 30 s (lazy static fixtures accumulate along the route), with the
// given WorldDef::static_fixture_reach_m (<= 0: every fixture up front).
double WorldHeapBytes(const sim::Scenario& s, double reach_m, std::size_t* fixtures) {
  const std::size_t before = mallinfo2().uordblks;
  sim::WorldDef def;
  def.static_fixture_reach_m = reach_m;
  sim::World world(s, def);
  const sim::RobotId id = world.CreateRobot(sim::RobotDef{}, s.start);
  world.SetCommand(id, {0.4, 0.3});
  for (int k = 0; k < 1800 && !world.HasContact(id); ++k) world.Step(1.0 / 60.0);
  *fixtures = world.static_fixture_count();
  return static_cast<double>(mallinfo2().uordblks) - static_cast<double>(before);
}

// Wall-time speedup of a trivially parallel arithmetic loop on 1 vs 2
// threads: what the machine itself offers right now (on an idle 2-core box
// ~2; on the shared one often ~1). Printed beside speedup_2_threads.
double ControlSpeedup() {
  double w[2] = {0.0, 0.0}, sink = 0.0;
  for (int t = 1; t <= 2; ++t) {
    const auto t0 = Clock::now();
    double s = 0.0;
#pragma omp parallel for num_threads(t) reduction(+ : s) schedule(dynamic, 1)
    for (int i = 0; i < 16; ++i) {
      double x = i;
      for (long k = 0; k < 4000000; ++k) x = x * 1.0000001 + 1e-9;
      s += x;
    }
    sink += s;
    w[t - 1] = std::chrono::duration<double>(Clock::now() - t0).count();
  }
  return sink > 0.0 ? w[0] / w[1] : 0.0;
}

}  // namespace

int RunRollout(const Args& args) {
  bool json = false;
  int repeats = 5, scene_count = 32;  // 128 episodes per scaling batch: a campaign generation runs hundreds
  std::string controller_path = "configs/controllers/paper_handmade.fll";
  std::string map_dir;
  for (std::size_t i = 0; i < args.size(); ++i) {
    if (args[i] == "--json") json = true;
    else if (args[i] == "--repeats" && i + 1 < args.size()) repeats = std::max(1, std::stoi(args[++i]));
    else if (args[i] == "--scenarios" && i + 1 < args.size()) scene_count = std::max(2, std::stoi(args[++i]));
    else if (args[i] == "--controller" && i + 1 < args.size()) controller_path = args[++i];
    else if (args[i] == "--map-dir" && i + 1 < args.size()) map_dir = args[++i];
    else {
      std::cerr << "flctune-bench rollout: unknown argument '" << args[i]
                << "' (--json, --repeats N, --scenarios N, --controller FLL, --map-dir DIR)\n";
      return 2;
    }
  }
  const std::string path = FindController(controller_path);
  const std::string text = ReadText(path);
  if (text.empty()) {
    std::cerr << "flctune-bench rollout: cannot read " << controller_path << " (run from the repository root)\n";
    return 2;
  }

  // room-50 scenes.
  sim::RoomOptions room;
  room.obstacle_count = 50;
  std::vector<sim::Scenario> scenes;
  for (int i = 0; i < scene_count; ++i) scenes.push_back(sim::GenerateRoom(room, 50, static_cast<std::uint64_t>(i)));

  // The large map: written, then loaded as a shared map would be.
  const bool temporary_map = map_dir.empty();
  if (temporary_map) {
    std::string templ = (std::filesystem::temp_directory_path() / "flctune-bench-office-XXXXXX").string();
    if (::mkdtemp(templ.data()) == nullptr) {
      std::cerr << "flctune-bench rollout: cannot create a temporary folder\n";
      return 2;
    }
    map_dir = templ;
  }
  std::filesystem::create_directories(map_dir);
  const OfficeMap office = WriteOfficeMap(map_dir);
  const auto load0 = Clock::now();
  const std::vector<sim::Scenario> map_scenes = sim::LoadScenarioSet(office.set_path);
  const double map_load_s = std::chrono::duration<double>(Clock::now() - load0).count();
  if (temporary_map) std::filesystem::remove_all(map_dir);
  const sim::StaticScene& map_static = *map_scenes.front().static_scene;

  const sim::RobotDef robot;
  const sim::SensorDef sensor;
  auto nav = std::make_shared<const core::NavigationController>(core::ReadFll(text, path),
                                                                control::NavigationOptionsFor(robot, sensor));
  const sim::ControllerFactory factory = control::MakeFuzzyControllerFactory(nav);
  { sim::World warmup(scenes[0]); }  // Box2D's one-time initialisation outside the timings

  // Memory of one World on the map: lazy static fixtures vs all up front.
  double lazy_kib = 0.0, eager_kib = 0.0;
  std::size_t lazy_fixtures = 0, eager_fixtures = 0;
  for (const sim::Scenario& s : map_scenes) {
    std::size_t f = 0;
    lazy_kib = std::max(lazy_kib, WorldHeapBytes(s, 1.0, &f) / 1024.0);
    lazy_fixtures = std::max(lazy_fixtures, f);
  }
  eager_kib = WorldHeapBytes(map_scenes.front(), 0.0, &eager_fixtures) / 1024.0;

  // The navigation pipelines of the shipped controllers (issue 10): memory,
  // map and online guidance around the same rules. Map mode's prior maps are
  // built once per scene and shared (as LoadScenarioSet arranges): built in
  // a warm-up pass, outside the timings, as a campaign amortises them over
  // every genome.
  sim::AttachPriorMapCaches(scenes);
  const char* const kPipelines[] = {"memory", "map", "online", "dwa"};
  const char* const kPipelineFiles[] = {"handmade_memory.toml", "handmade_map.toml", "handmade_online.toml", "dwa.toml"};
  std::vector<sim::ControllerFactory> pipeline_factories;
  for (const char* name : kPipelineFiles) {
    const std::string file = FindController(std::string("configs/controllers/") + name);
    try {
      sim::RobotConfig rc;
      pipeline_factories.push_back(apps::MakeControllerFactory(apps::LoadControllerFile(file), rc));
    } catch (const std::exception& e) {
      std::cerr << "flctune-bench rollout: " << e.what() << " (run from the repository root)\n";
      return 2;
    }
  }
  for (const sim::Scenario& s : scenes) {
    std::unique_ptr<sim::Controller> c = pipeline_factories[1]();
    sim::RunEpisode(s, robot, sensor, *c, sim::EpisodeOptions{});
  }
  std::vector<std::vector<double>> pipeline_rtf(4);

  const double load = LoadAverage();
  std::vector<double> bare, full, speedup, bare_wall, full_wall, cpu_ratio, control, map_rtf, map_ratio;
  double checksum = 0.0;
  std::size_t successes = 0, collisions = 0, timeouts = 0;
  std::size_t map_success = 0, map_collision = 0, map_timeout = 0;
  double map_sim_s = 0.0;
  for (int rep = 0; rep < repeats; ++rep) {
    // (a) bare loop
    auto t0 = Clock::now();
    double c0 = ThreadCpuSeconds();
    double sim_s = 0.0;
    for (const sim::Scenario& s : scenes) sim_s += BareLoop(s, 30.0, 1, &checksum);
    double wall = std::chrono::duration<double>(Clock::now() - t0).count();
    bare.push_back(sim_s / (ThreadCpuSeconds() - c0));
    bare_wall.push_back(sim_s / wall);

    // Full episodes on `set`, one core; outcomes counted in the first repeat.
    const auto run_full = [&](const std::vector<sim::Scenario>& set, std::size_t* success, std::size_t* collision,
                              std::size_t* timeout) {
      double simulated = 0.0;
      for (std::size_t i = 0; i < set.size(); ++i) {
        std::unique_ptr<sim::Controller> c = factory();
        sim::EpisodeOptions eo;
        eo.noise_key = i;
        const sim::EpisodeResult r = sim::RunEpisode(set[i], robot, sensor, *c, eo);
        simulated += r.time_s;
        if (rep == 0) {
          *success += r.outcome == sim::Outcome::kSuccess;
          *collision += r.outcome == sim::Outcome::kCollision;
          *timeout += r.outcome == sim::Outcome::kTimeout;
        }
      }
      return simulated;
    };

    // (b) full episodes, one core
    t0 = Clock::now();
    c0 = ThreadCpuSeconds();
    sim_s = run_full(scenes, &successes, &collisions, &timeouts);
    wall = std::chrono::duration<double>(Clock::now() - t0).count();
    full.push_back(sim_s / (ThreadCpuSeconds() - c0));
    full_wall.push_back(sim_s / wall);

    // (c2) full episodes on the large map, one core, right after (b)
    c0 = ThreadCpuSeconds();
    sim_s = run_full(map_scenes, &map_success, &map_collision, &map_timeout);
    map_sim_s = sim_s;
    map_rtf.push_back(sim_s / (ThreadCpuSeconds() - c0));
    map_ratio.push_back(map_rtf.back() / full.back());

    // (c) the pipelines, whole episodes, one core
    for (std::size_t p = 0; p < pipeline_factories.size(); ++p) {
      c0 = ThreadCpuSeconds();
      sim_s = 0.0;
      for (std::size_t i = 0; i < scenes.size(); ++i) {
        std::unique_ptr<sim::Controller> c = pipeline_factories[p]();
        sim::EpisodeOptions eo;
        eo.noise_key = i;
        sim_s += sim::RunEpisode(scenes[i], robot, sensor, *c, eo).time_s;
      }
      pipeline_rtf[p].push_back(sim_s / (ThreadCpuSeconds() - c0));
    }

    // 2-thread scaling of a batch (the scenes, 4 times: enough work to balance)
    const std::vector<sim::ControllerFactory> controllers(4, factory);
    sim::BatchOptions b;
    b.threads = 1;
    t0 = Clock::now();
    double p0 = ProcessCpuSeconds();
    const auto r1 = sim::RunBatch(controllers, scenes, robot, sensor, b);
    const double w1 = std::chrono::duration<double>(Clock::now() - t0).count();
    const double cpu1 = ProcessCpuSeconds() - p0;
    b.threads = 2;
    t0 = Clock::now();
    p0 = ProcessCpuSeconds();
    const auto r2 = sim::RunBatch(controllers, scenes, robot, sensor, b);
    const double w2 = std::chrono::duration<double>(Clock::now() - t0).count();
    cpu_ratio.push_back((ProcessCpuSeconds() - p0) / cpu1);
    for (std::size_t i = 0; i < r1.size(); ++i) {
      if (r1[i].time_s != r2[i].time_s || r1[i].path_length_m != r2[i].path_length_m) {
        std::cerr << "flctune-bench rollout: 1- and 2-thread results differ at episode " << i << "\n";
        return 1;
      }
    }
    speedup.push_back(w1 / w2);
    control.push_back(ControlSpeedup());
  }

  const double rtf_bare = Median(bare), rtf_full = Median(full), sp = Median(speedup);
  if (json) {
    nlohmann::json j;
    j["suite"] = "rollout";
    j["scene"] = "room-50";
    j["scenes"] = scene_count;
    j["repeats"] = repeats;
    j["rtf_bare"] = rtf_bare;
    j["rtf_full"] = rtf_full;
    j["full_over_bare"] = rtf_full / rtf_bare;
    j["speedup_2_threads"] = sp;
    j["rtf_bare_wall"] = Median(bare_wall);
    j["rtf_full_wall"] = Median(full_wall);
    j["load_average_1min"] = load;
    j["cpu_2_threads_over_1"] = Median(cpu_ratio);
    j["control_speedup_2_threads"] = Median(control);
    j["episodes_success"] = successes;
    j["episodes_collision"] = collisions;
    j["episodes_timeout"] = timeouts;
    j["map"] = "office-50x50 (generated, office_map.hpp)";
    j["map_boxes"] = map_static.obstacles().size();
    j["map_tasks"] = map_scenes.size();
    j["map_grid_cell_m"] = map_static.cell_m();
    j["map_static_scene_mib"] = static_cast<double>(map_static.memory_bytes()) / (1024.0 * 1024.0);
    j["map_load_s"] = map_load_s;
    j["map_sim_s"] = map_sim_s;
    j["map_world_kib"] = lazy_kib;
    j["map_world_fixtures"] = lazy_fixtures;
    j["map_world_kib_all_fixtures"] = eager_kib;
    j["rtf_map_large"] = Median(map_rtf);
    j["map_over_room"] = Median(map_ratio);
    j["map_episodes_success"] = map_success;
    j["map_episodes_collision"] = map_collision;
    j["map_episodes_timeout"] = map_timeout;
    j["rtf_memory"] = Median(pipeline_rtf[0]);
    j["rtf_map"] = Median(pipeline_rtf[1]);
    j["rtf_online"] = Median(pipeline_rtf[2]);
    j["rtf_dwa"] = Median(pipeline_rtf[3]);
    std::cout << j.dump(2) << "\n";
  } else {
    std::printf("rollout on room-50 (%d scenes, median of %d repeats)\n", scene_count, repeats);
    std::printf("  rtf_bare           %10.0f   (CPU time of this thread)\n", rtf_bare);
    std::printf("  rtf_full           %10.0f   (target >= 7000)\n", rtf_full);
    std::printf("  full_over_bare     %10.3f   (target >= 0.9)\n", rtf_full / rtf_bare);
    for (std::size_t p = 0; p < 4; ++p) {
      std::printf("  rtf_%-14s %10.0f   (%s%s)\n", kPipelines[p], Median(pipeline_rtf[p]), kPipelineFiles[p],
                  p < 3 ? "; target >= 5000" : "");
    }
    std::printf("  speedup_2_threads  %10.3f   (target >= 1.85; wall time, load average %.1f)\n", sp, load);
    std::printf("  control speedup    %10.3f   (trivial parallel loop: what the machine gives now)\n", Median(control));
    std::printf("  CPU 2 thr / 1 thr  %10.3f   (1 = no parallel overhead)\n", Median(cpu_ratio));
    std::printf("  wall-time RTFs     %10.0f bare, %.0f full\n", Median(bare_wall), Median(full_wall));
    std::printf("  paper controller outcomes (rep 1): %zu success, %zu collision, %zu timeout\n", successes,
                collisions, timeouts);
    std::printf("large map: office 50 x 50 m, %zu boxes, %zu tasks, grid cell %.2f m, static scene %.2f MiB, "
                "loaded in %.2f s\n",
                map_static.obstacles().size(), map_scenes.size(), map_static.cell_m(),
                static_cast<double>(map_static.memory_bytes()) / (1024.0 * 1024.0), map_load_s);
    std::printf("  World heap per thread: %.0f KiB (at most %zu static fixtures, lazy); %.0f KiB with all %zu up front\n",
                lazy_kib, lazy_fixtures, eager_kib, eager_fixtures);
    std::printf("  rtf_map_large      %10.0f   (CPU time of this thread; %.0f s simulated per repeat)\n",
                Median(map_rtf), map_sim_s);
    std::printf("  map_over_room      %10.3f   (target >= 0.8)\n", Median(map_ratio));
    std::printf("  outcomes (rep 1): %zu success, %zu collision, %zu timeout\n", map_success, map_collision,
                map_timeout);
  }
  return checksum < 0 ? 1 : 0;
}

}  // namespace flctune::bench
