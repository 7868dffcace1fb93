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

struct RolloutArgs {
  bool json = false;
  int repeats = 5, scene_count = 32;  // 128 episodes per scaling batch: a campaign generation runs hundreds
  std::string controller_path = "configs/controllers/paper_handmade.fll";
  std::string map_dir;
};

// False (with the message printed) for an unknown argument.
bool ParseRolloutArgs(const Args& args, RolloutArgs* out) {
  for (std::size_t i = 0; i < args.size(); ++i) {
    if (args[i] == "--json") out->json = true;
    else if (args[i] == "--repeats" && i + 1 < args.size()) out->repeats = std::max(1, std::stoi(args[++i]));
    else if (args[i] == "--scenarios" && i + 1 < args.size()) out->scene_count = std::max(2, std::stoi(args[++i]));
    else if (args[i] == "--controller" && i + 1 < args.size()) out->controller_path = args[++i];
    else if (args[i] == "--map-dir" && i + 1 < args.size()) out->map_dir = args[++i];
    else {
      std::cerr << "flctune-bench rollout: unknown argument '" << args[i]
                << "' (--json, --repeats N, --scenarios N, --controller FLL, --map-dir DIR)\n";
      return false;
    }
  }
  return true;
}

// The large map: written into `map_dir` (a temporary folder, removed again,
// when empty), then loaded as a shared map would be. False (with the
// message printed) when the temporary folder cannot be made.
bool LoadLargeMap(std::string map_dir, std::vector<sim::Scenario>* scenes, double* load_s) {
  const bool temporary_map = map_dir.empty();
  if (temporary_map) {
    std::string templ = (std::filesystem::temp_directory_path() / "flctune-bench-office-XXXXXX").string();
    if (::mkdtemp(templ.data()) == nullptr) {
      std::cerr << "flctune-bench rollout: cannot create a temporary folder\n";
      return false;
    }
    map_dir = templ;
  }
  std::filesystem::create_directories(map_dir);
  const OfficeMap office = WriteOfficeMap(map_dir);
  const auto load0 = Clock::now();
  *scenes = sim::LoadScenarioSet(office.set_path);
  *load_s = std::chrono::duration<double>(Clock::now() - load0).count();
  if (temporary_map) std::filesystem::remove_all(map_dir);
  return true;
}

// Memory of one World on the map: lazy static fixtures vs all up front.
struct WorldMemory {
  double lazy_kib = 0.0, eager_kib = 0.0;
  std::size_t lazy_fixtures = 0, eager_fixtures = 0;
};

WorldMemory MeasureWorldMemory(const std::vector<sim::Scenario>& map_scenes) {
  WorldMemory m;
  for (const sim::Scenario& s : map_scenes) {
    std::size_t f = 0;
    m.lazy_kib = std::max(m.lazy_kib, WorldHeapBytes(s, 1.0, &f) / 1024.0);
    m.lazy_fixtures = std::max(m.lazy_fixtures, f);
  }
  m.eager_kib = WorldHeapBytes(map_scenes.front(), 0.0, &m.eager_fixtures) / 1024.0;
  return m;
}

// The navigation pipelines of the shipped controllers (issue 10): memory,
// map and online guidance around the same rules, and the DWA baseline.
const char* const kPipelines[] = {"memory", "map", "online", "dwa"};
const char* const kPipelineFiles[] = {"handmade_memory.toml", "handmade_map.toml", "handmade_online.toml", "dwa.toml"};

// False (with the message printed) when a controller file cannot be loaded.
bool LoadPipelines(std::vector<sim::ControllerFactory>* factories) {
  for (const char* name : kPipelineFiles) {
    const std::string file = FindController(std::string("configs/controllers/") + name);
    try {
      sim::RobotConfig rc;
      factories->push_back(apps::MakeControllerFactory(apps::LoadControllerFile(file), rc));
    } catch (const std::exception& e) {
      std::cerr << "flctune-bench rollout: " << e.what() << " (run from the repository root)\n";
      return false;
    }
  }
  return true;
}

struct Outcomes {
  std::size_t success = 0, collision = 0, timeout = 0;
};

// What the repeats measure; each vector has one entry per repeat.
struct RolloutFigures {
  std::vector<double> bare, full, speedup, bare_wall, full_wall, cpu_ratio, control, map_rtf, map_ratio;
  std::vector<std::vector<double>> pipeline_rtf = std::vector<std::vector<double>>(4);
  double checksum = 0.0;
  Outcomes room, map;  // of the paper controller, first repeat
  double map_sim_s = 0.0;
};

struct RolloutSetup {
  std::vector<sim::Scenario> scenes, map_scenes;
  sim::RobotDef robot;
  sim::SensorDef sensor;
  sim::ControllerFactory factory;
  std::vector<sim::ControllerFactory> pipeline_factories;
};

// Full episodes on `set`, one core; outcomes counted when `outcomes` is given.
double RunFull(const RolloutSetup& setup, const std::vector<sim::Scenario>& set, Outcomes* outcomes) {
  double simulated = 0.0;
  for (std::size_t i = 0; i < set.size(); ++i) {
    std::unique_ptr<sim::Controller> c = setup.factory();
    sim::EpisodeOptions eo;
    eo.noise_key = i;
    const sim::EpisodeResult r = sim::RunEpisode(set[i], setup.robot, setup.sensor, *c, eo);
    simulated += r.time_s;
    if (outcomes) {
      outcomes->success += r.outcome == sim::Outcome::kSuccess;
      outcomes->collision += r.outcome == sim::Outcome::kCollision;
      outcomes->timeout += r.outcome == sim::Outcome::kTimeout;
    }
  }
  return simulated;
}

// One repeat of every measurement. False (with the message printed) when the
// 1- and 2-thread batches differ.
bool RunRepeat(const RolloutSetup& setup, int rep, RolloutFigures* fig) {
  const std::vector<sim::Scenario>& scenes = setup.scenes;
  // (a) bare loop
  auto t0 = Clock::now();
  double c0 = ThreadCpuSeconds();
  double sim_s = 0.0;
  for (const sim::Scenario& s : scenes) sim_s += BareLoop(s, 30.0, 1, &fig->checksum);
  double wall = std::chrono::duration<double>(Clock::now() - t0).count();
  fig->bare.push_back(sim_s / (ThreadCpuSeconds() - c0));
  fig->bare_wall.push_back(sim_s / wall);

  // (b) full episodes, one core
  t0 = Clock::now();
  c0 = ThreadCpuSeconds();
  sim_s = RunFull(setup, scenes, rep == 0 ? &fig->room : nullptr);
  wall = std::chrono::duration<double>(Clock::now() - t0).count();
  fig->full.push_back(sim_s / (ThreadCpuSeconds() - c0));
  fig->full_wall.push_back(sim_s / wall);

  // (c2) full episodes on the large map, one core, right after (b)
  c0 = ThreadCpuSeconds();
  sim_s = RunFull(setup, setup.map_scenes, rep == 0 ? &fig->map : nullptr);
  fig->map_sim_s = sim_s;
  fig->map_rtf.push_back(sim_s / (ThreadCpuSeconds() - c0));
  fig->map_ratio.push_back(fig->map_rtf.back() / fig->full.back());

  // (c) the pipelines, whole episodes, one core
  for (std::size_t p = 0; p < setup.pipeline_factories.size(); ++p) {
    c0 = ThreadCpuSeconds();
    sim_s = 0.0;
    for (std::size_t i = 0; i < scenes.size(); ++i) {
      std::unique_ptr<sim::Controller> c = setup.pipeline_factories[p]();
      sim::EpisodeOptions eo;
      eo.noise_key = i;
      sim_s += sim::RunEpisode(scenes[i], setup.robot, setup.sensor, *c, eo).time_s;
    }
    fig->pipeline_rtf[p].push_back(sim_s / (ThreadCpuSeconds() - c0));
  }

  // 2-thread scaling of a batch (the scenes, 4 times: enough work to balance)
  const std::vector<sim::ControllerFactory> controllers(4, setup.factory);
  sim::BatchOptions b;
  b.threads = 1;
  t0 = Clock::now();
  double p0 = ProcessCpuSeconds();
  const auto r1 = sim::RunBatch(controllers, scenes, setup.robot, setup.sensor, b);
  const double w1 = std::chrono::duration<double>(Clock::now() - t0).count();
  const double cpu1 = ProcessCpuSeconds() - p0;
  b.threads = 2;
  t0 = Clock::now();
  p0 = ProcessCpuSeconds();
  const auto r2 = sim::RunBatch(controllers, scenes, setup.robot, setup.sensor, b);
  const double w2 = std::chrono::duration<double>(Clock::now() - t0).count();
  fig->cpu_ratio.push_back((ProcessCpuSeconds() - p0) / cpu1);
  for (std::size_t i = 0; i < r1.size(); ++i) {
    if (r1[i].time_s != r2[i].time_s || r1[i].path_length_m != r2[i].path_length_m) {
      std::cerr << "flctune-bench rollout: 1- and 2-thread results differ at episode " << i << "\n";
      return false;
    }
  }
  fig->speedup.push_back(w1 / w2);
  fig->control.push_back(ControlSpeedup());
  return true;
}

// What the printers need beside the figures.
struct RolloutReport {
  const RolloutArgs& args;
  const RolloutSetup& setup;
  const RolloutFigures& fig;
  const WorldMemory& memory;
  double map_load_s, load;
};

void PrintRolloutJson(const RolloutReport& r) {
  const RolloutFigures& fig = r.fig;
  const sim::StaticScene& map_static = *r.setup.map_scenes.front().static_scene;
  const double rtf_bare = Median(fig.bare), rtf_full = Median(fig.full);
  nlohmann::json j;
  j["suite"] = "rollout";
  j["scene"] = "room-50";
  j["scenes"] = r.args.scene_count;
  j["repeats"] = r.args.repeats;
  j["rtf_bare"] = rtf_bare;
  j["rtf_full"] = rtf_full;
  j["full_over_bare"] = rtf_full / rtf_bare;
  j["speedup_2_threads"] = Median(fig.speedup);
  j["rtf_bare_wall"] = Median(fig.bare_wall);
  j["rtf_full_wall"] = Median(fig.full_wall);
  j["load_average_1min"] = r.load;
  j["cpu_2_threads_over_1"] = Median(fig.cpu_ratio);
  j["control_speedup_2_threads"] = Median(fig.control);
  j["episodes_success"] = fig.room.success;
  j["episodes_collision"] = fig.room.collision;
  j["episodes_timeout"] = fig.room.timeout;
  j["map"] = "office-50x50 (generated, office_map.hpp)";
  j["map_boxes"] = map_static.obstacles().size();
  j["map_tasks"] = r.setup.map_scenes.size();
  j["map_grid_cell_m"] = map_static.cell_m();
  j["map_static_scene_mib"] = static_cast<double>(map_static.memory_bytes()) / (1024.0 * 1024.0);
  j["map_load_s"] = r.map_load_s;
  j["map_sim_s"] = fig.map_sim_s;
  j["map_world_kib"] = r.memory.lazy_kib;
  j["map_world_fixtures"] = r.memory.lazy_fixtures;
  j["map_world_kib_all_fixtures"] = r.memory.eager_kib;
  j["rtf_map_large"] = Median(fig.map_rtf);
  j["map_over_room"] = Median(fig.map_ratio);
  j["map_episodes_success"] = fig.map.success;
  j["map_episodes_collision"] = fig.map.collision;
  j["map_episodes_timeout"] = fig.map.timeout;
  j["rtf_memory"] = Median(fig.pipeline_rtf[0]);
  j["rtf_map"] = Median(fig.pipeline_rtf[1]);
  j["rtf_online"] = Median(fig.pipeline_rtf[2]);
  j["rtf_dwa"] = Median(fig.pipeline_rtf[3]);
  std::cout << j.dump(2) << "\n";
}

void PrintRolloutText(const RolloutReport& r) {
  const RolloutFigures& fig = r.fig;
  const sim::StaticScene& map_static = *r.setup.map_scenes.front().static_scene;
  const double rtf_bare = Median(fig.bare), rtf_full = Median(fig.full);
  std::printf("rollout on room-50 (%d scenes, median of %d repeats)\n", r.args.scene_count, r.args.repeats);
  std::printf("  rtf_bare           %10.0f   (CPU time of this thread)\n", rtf_bare);
  std::printf("  rtf_full           %10.0f   (target >= 7000)\n", rtf_full);
  std::printf("  full_over_bare     %10.3f   (target >= 0.9)\n", rtf_full / rtf_bare);
  for (std::size_t p = 0; p < 4; ++p) {
    std::printf("  rtf_%-14s %10.0f   (%s%s)\n", kPipelines[p], Median(fig.pipeline_rtf[p]), kPipelineFiles[p],
                p < 3 ? "; target >= 5000" : "");
  }
  std::printf("  speedup_2_threads  %10.3f   (target >= 1.85; wall time, load average %.1f)\n", Median(fig.speedup),
              r.load);
  std::printf("  control speedup    %10.3f   (trivial parallel loop: what the machine gives now)\n", Median(fig.control));
  std::printf("  CPU 2 thr / 1 thr  %10.3f   (1 = no parallel overhead)\n", Median(fig.cpu_ratio));
  std::printf("  wall-time RTFs     %10.0f bare, %.0f full\n", Median(fig.bare_wall), Median(fig.full_wall));
  std::printf("  paper controller outcomes (rep 1): %zu success, %zu collision, %zu timeout\n", fig.room.success,
              fig.room.collision, fig.room.timeout);
  std::printf("large map: office 50 x 50 m, %zu boxes, %zu tasks, grid cell %.2f m, static scene %.2f MiB, "
              "loaded in %.2f s\n",
              map_static.obstacles().size(), r.setup.map_scenes.size(), map_static.cell_m(),
              static_cast<double>(map_static.memory_bytes()) / (1024.0 * 1024.0), r.map_load_s);
  std::printf("  World heap per thread: %.0f KiB (at most %zu static fixtures, lazy); %.0f KiB with all %zu up front\n",
              r.memory.lazy_kib, r.memory.lazy_fixtures, r.memory.eager_kib, r.memory.eager_fixtures);
  std::printf("  rtf_map_large      %10.0f   (CPU time of this thread; %.0f s simulated per repeat)\n",
              Median(fig.map_rtf), fig.map_sim_s);
  std::printf("  map_over_room      %10.3f   (target >= 0.8)\n", Median(fig.map_ratio));
  std::printf("  outcomes (rep 1): %zu success, %zu collision, %zu timeout\n", fig.map.success, fig.map.collision,
              fig.map.timeout);
}

}  // namespace

int RunRollout(const Args& argv) {
  RolloutArgs args;
  if (!ParseRolloutArgs(argv, &args)) return 2;
  const std::string path = FindController(args.controller_path);
  const std::string text = ReadText(path);
  if (text.empty()) {
    std::cerr << "flctune-bench rollout: cannot read " << args.controller_path << " (run from the repository root)\n";
    return 2;
  }

  RolloutSetup setup;
  // room-50 scenes.
  sim::RoomOptions room;
  room.obstacle_count = 50;
  for (int i = 0; i < args.scene_count; ++i) {
    setup.scenes.push_back(sim::GenerateRoom(room, 50, static_cast<std::uint64_t>(i)));
  }
  double map_load_s = 0.0;
  if (!LoadLargeMap(args.map_dir, &setup.map_scenes, &map_load_s)) return 2;

  auto nav = std::make_shared<const core::NavigationController>(core::ReadFll(text, path),
                                                                control::NavigationOptionsFor(setup.robot, setup.sensor));
  setup.factory = control::MakeFuzzyControllerFactory(nav);
  { sim::World warmup(setup.scenes[0]); }  // Box2D's one-time initialisation outside the timings
  const WorldMemory memory = MeasureWorldMemory(setup.map_scenes);

  // Map mode's prior maps are built once per scene and shared (as
  // LoadScenarioSet arranges): built in a warm-up pass, outside the
  // timings, as a campaign amortises them over every genome.
  sim::AttachPriorMapCaches(setup.scenes);
  if (!LoadPipelines(&setup.pipeline_factories)) return 2;
  for (const sim::Scenario& s : setup.scenes) {
    std::unique_ptr<sim::Controller> c = setup.pipeline_factories[1]();
    sim::RunEpisode(s, setup.robot, setup.sensor, *c, sim::EpisodeOptions{});
  }

  const double load = LoadAverage();
  RolloutFigures fig;
  for (int rep = 0; rep < args.repeats; ++rep) {
    if (!RunRepeat(setup, rep, &fig)) return 1;
  }
  const RolloutReport report{args, setup, fig, memory, map_load_s, load};
  if (args.json) PrintRolloutJson(report);
  else PrintRolloutText(report);
  return fig.checksum < 0 ? 1 : 0;
}

}  // namespace flctune::bench
