// flctune-bench rollout [--json] [--repeats N] [--scenarios N (default 32)] [--controller FLL]
//
// Real-time factor (simulated seconds per wall-clock second) of the
// simulator on the scene room-50: a 10 x 10 m room, 50 static obstacles
// (boxes and cylinders, the room generator's mix) and 4 walls, seeds 0..N-1.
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
//   speedup_2_threads = wall(1 thread) / wall(2 threads) of the same RunBatch
//              of full episodes (OpenMP, dynamic schedule).
//   control_speedup_2_threads = the same ratio for a trivially parallel
//              arithmetic loop, measured alongside: the machine's share now.
//   cpu_2_threads_over_1 = process CPU time of that batch with 2 threads over
//              1 thread: the parallel overhead, measurable even on a loaded machine.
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
#include <unistd.h>

#include <nlohmann/json.hpp>

#include "bench.hpp"
#include "flctune/core/fll.hpp"
#include "flctune/core/navigation.hpp"
#include "flctune/apps/controller_file.hpp"
#include "flctune/sim/episode.hpp"
#include "flctune/sim/fuzzy_controller.hpp"
#include "flctune/sim/guidance.hpp"
#include "flctune/sim/generators.hpp"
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
  for (std::size_t i = 0; i < args.size(); ++i) {
    if (args[i] == "--json") json = true;
    else if (args[i] == "--repeats" && i + 1 < args.size()) repeats = std::max(1, std::stoi(args[++i]));
    else if (args[i] == "--scenarios" && i + 1 < args.size()) scene_count = std::max(2, std::stoi(args[++i]));
    else if (args[i] == "--controller" && i + 1 < args.size()) controller_path = args[++i];
    else {
      std::cerr << "flctune-bench rollout: unknown argument '" << args[i]
                << "' (--json, --repeats N, --scenarios N, --controller FLL)\n";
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

  const sim::RobotDef robot;
  const sim::SensorDef sensor;
  auto nav = std::make_shared<const core::NavigationController>(core::ReadFll(text, path),
                                                                sim::NavigationOptionsFor(robot, sensor));
  const sim::ControllerFactory factory = sim::MakeFuzzyControllerFactory(nav);
  { sim::World warmup(scenes[0]); }  // Box2D's one-time initialisation outside the timings

  // The navigation pipelines of the shipped controllers (issue 10): memory,
  // map and online guidance around the same rules. Map mode's prior maps are
  // built once per scene and shared (as LoadScenarioSet arranges): built in
  // a warm-up pass, outside the timings, as a campaign amortises them over
  // every genome.
  sim::AttachPriorMapCaches(scenes);
  const char* const kPipelines[] = {"memory", "map", "online"};
  std::vector<sim::ControllerFactory> pipeline_factories;
  for (const char* name : kPipelines) {
    const std::string file = FindController(std::string("configs/controllers/handmade_") + name + ".toml");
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
  std::vector<std::vector<double>> pipeline_rtf(3);

  const double load = LoadAverage();
  std::vector<double> bare, full, speedup, bare_wall, full_wall, cpu_ratio, control;
  double checksum = 0.0;
  std::size_t successes = 0, collisions = 0, timeouts = 0;
  for (int rep = 0; rep < repeats; ++rep) {
    // (a) bare loop
    auto t0 = Clock::now();
    double c0 = ThreadCpuSeconds();
    double sim_s = 0.0;
    for (const sim::Scenario& s : scenes) sim_s += BareLoop(s, 30.0, 1, &checksum);
    double wall = std::chrono::duration<double>(Clock::now() - t0).count();
    bare.push_back(sim_s / (ThreadCpuSeconds() - c0));
    bare_wall.push_back(sim_s / wall);

    // (b) full episodes, one core
    t0 = Clock::now();
    c0 = ThreadCpuSeconds();
    sim_s = 0.0;
    for (std::size_t i = 0; i < scenes.size(); ++i) {
      std::unique_ptr<sim::Controller> c = factory();
      sim::EpisodeOptions eo;
      eo.noise_key = i;
      const sim::EpisodeResult r = sim::RunEpisode(scenes[i], robot, sensor, *c, eo);
      sim_s += r.time_s;
      if (rep == 0) {
        successes += r.outcome == sim::Outcome::kSuccess;
        collisions += r.outcome == sim::Outcome::kCollision;
        timeouts += r.outcome == sim::Outcome::kTimeout;
      }
    }
    wall = std::chrono::duration<double>(Clock::now() - t0).count();
    full.push_back(sim_s / (ThreadCpuSeconds() - c0));
    full_wall.push_back(sim_s / wall);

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
    j["rtf_memory"] = Median(pipeline_rtf[0]);
    j["rtf_map"] = Median(pipeline_rtf[1]);
    j["rtf_online"] = Median(pipeline_rtf[2]);
    std::cout << j.dump(2) << "\n";
  } else {
    std::printf("rollout on room-50 (%d scenes, median of %d repeats)\n", scene_count, repeats);
    std::printf("  rtf_bare           %10.0f   (CPU time of this thread)\n", rtf_bare);
    std::printf("  rtf_full           %10.0f   (target >= 7000)\n", rtf_full);
    std::printf("  full_over_bare     %10.3f   (target >= 0.9)\n", rtf_full / rtf_bare);
    for (std::size_t p = 0; p < 3; ++p) {
      std::printf("  rtf_%-14s %10.0f   (handmade_%s.toml; target >= 5000)\n", kPipelines[p], Median(pipeline_rtf[p]),
                  kPipelines[p]);
    }
    std::printf("  speedup_2_threads  %10.3f   (target >= 1.85; wall time, load average %.1f)\n", sp, load);
    std::printf("  control speedup    %10.3f   (trivial parallel loop: what the machine gives now)\n", Median(control));
    std::printf("  CPU 2 thr / 1 thr  %10.3f   (1 = no parallel overhead)\n", Median(cpu_ratio));
    std::printf("  wall-time RTFs     %10.0f bare, %.0f full\n", Median(bare_wall), Median(full_wall));
    std::printf("  paper controller outcomes (rep 1): %zu success, %zu collision, %zu timeout\n", successes,
                collisions, timeouts);
  }
  return checksum < 0 ? 1 : 0;
}

}  // namespace flctune::bench
