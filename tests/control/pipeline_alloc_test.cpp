// The navigation pipeline does not allocate per control step (issue 10):
// operator new is counted in this test binary while a PipelineController
// with memory and each guidance mode runs whole episodes, step by step,
// after Begin() has sized its buffers.
#include <gtest/gtest.h>

#include <atomic>
#include <cstdlib>
#include <memory>
#include <new>

#include "flctune/control/fuzzy_controller.hpp"
#include "flctune/core/formats.hpp"
#include "flctune/sim/episode.hpp"
#include "flctune/sim/generators.hpp"
#include "flctune/sim/guidance.hpp"
#include "flctune/sim/pipeline.hpp"

namespace {
std::atomic<long long> g_news{0};
}  // namespace

void* operator new(std::size_t n) {
  ++g_news;
  if (void* p = std::malloc(n ? n : 1)) return p;
  throw std::bad_alloc();
}
void operator delete(void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }

using namespace flctune;

namespace {

// Counts the allocations of Act() only: the controller is stepped by this
// wrapper inside an ordinary RunEpisode.
class Counting : public sim::Controller {
 public:
  explicit Counting(std::unique_ptr<sim::Controller> inner) : inner_(std::move(inner)) {}
  void Begin(const sim::EpisodeInfo& info) override { inner_->Begin(info); }
  sim::Command Act(const sim::Observation& o) override {
    const long long before = g_news.load();
    const sim::Command c = inner_->Act(o);
    if (++steps_ > 1) act_news_ += g_news.load() - before;  // step 1 plans online mode's first path
    return c;
  }
  long long act_news() const { return act_news_; }
  long long steps() const { return steps_; }

 private:
  std::unique_ptr<sim::Controller> inner_;
  long long act_news_ = 0, steps_ = 0;
};

TEST(PipelineAllocation, NoAllocationPerControlStep) {
  const core::Engine rules = core::ReadRuleSetFile(std::string(FLCTUNE_SOURCE_DIR) + "/configs/controllers/paper_handmade.fll");
  const sim::RobotDef robot;
  const sim::SensorDef sensor;
  auto nav = std::make_shared<const core::NavigationController>(rules, control::NavigationOptionsFor(robot, sensor));
  sim::RoomOptions room;
  room.obstacle_count = 20;
  std::vector<sim::Scenario> scenes;
  for (int i = 0; i < 4; ++i) scenes.push_back(sim::GenerateRoom(room, 77, static_cast<std::uint64_t>(i)));
  sim::AttachPriorMapCaches(scenes);
  for (sim::GuidanceMode mode : {sim::GuidanceMode::kGoal, sim::GuidanceMode::kMap, sim::GuidanceMode::kOnline}) {
    sim::PipelineOptions p;
    p.perception.memory_s = 3.0;
    p.perception.custom_sectors = true;
    p.guidance.mode = mode;
    for (const sim::Scenario& s : scenes) {
      Counting c(std::make_unique<sim::PipelineController>(std::make_unique<control::FuzzyController>(nav), p, sensor));
      sim::RunEpisode(s, robot, sensor, c, sim::EpisodeOptions{});
      EXPECT_GT(c.steps(), 30) << s.name;
      EXPECT_EQ(c.act_news(), 0) << sim::ToString(mode) << " on " << s.name << ": " << c.act_news()
                                 << " allocations in " << c.steps() << " steps";
    }
  }
}

}  // namespace
