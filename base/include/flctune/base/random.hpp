// Counter-based random streams (Philox4x32-10, Salmon et al., SC'11).
//
// Why counter-based: a draw is a pure function of (seed, key, draw index), so
// results do not depend on which thread or MPI rank makes the draw, nor on
// the order in which episodes run. There is no generator state to share,
// lock or checkpoint: a stream is rebuilt from its key anywhere.
//
// Model
//   StreamKey{seed, purpose, a, b, c}  names one stream, e.g.
//     {campaign seed, Purpose::kSensorNoise, generation, scenario, 0}
//   Stream(key).Uniform() returns draw 0, 1, 2, ... of that stream.
//
//   The key's five words are first hashed by one Philox block into a 128-bit
//   stream id; draw i is Philox(counter = {i, id2, id3}, key = {id0, id1}).
//   Each block yields four 32-bit words, used in turn.
//
// Stream is a tiny value (no heap); copy it to fork a replayable sub-stream.
#pragma once

#include <array>
#include <cmath>
#include <cstdint>

namespace flctune {

// Philox4x32 with 10 rounds: the Random123 reference function. Pure.
inline std::array<std::uint32_t, 4> Philox4x32(std::array<std::uint32_t, 4> counter,
                                               std::array<std::uint32_t, 2> key) {
  constexpr std::uint32_t kM0 = 0xD2511F53u, kM1 = 0xCD9E8D57u;
  constexpr std::uint32_t kW0 = 0x9E3779B9u, kW1 = 0xBB67AE85u;
  for (int round = 0; round < 10; ++round) {
    const std::uint64_t p0 = std::uint64_t{kM0} * counter[0];
    const std::uint64_t p1 = std::uint64_t{kM1} * counter[2];
    counter = {static_cast<std::uint32_t>(p1 >> 32) ^ counter[1] ^ key[0], static_cast<std::uint32_t>(p1),
               static_cast<std::uint32_t>(p0 >> 32) ^ counter[3] ^ key[1], static_cast<std::uint32_t>(p0)};
    key[0] += kW0;
    key[1] += kW1;
  }
  return counter;
}

// What a stream is for; part of its key so that two purposes never share draws.
// Append new values at the end: changing a value changes every result.
enum class Purpose : std::uint32_t {
  kGeneric = 0,
  kOptimizer = 1,      // GA/PSO operators: (generation, individual, operator)
  kInitialPopulation = 2,
  kScenario = 3,       // scenario generators: (scenario seed, index, 0)
  kSensorNoise = 4,    // depth noise: (episode key words)
  kMigration = 5,      // island model
  kBootstrap = 6,      // statistics
  kCampaign = 7,       // campaign-level choices (e.g. per-generation training subsets)
  kOdometryNoise = 8,  // wheel-odometry drift: (episode key, physics step, 0)
};

struct StreamKey {
  std::uint64_t seed = 0;
  Purpose purpose = Purpose::kGeneric;
  std::uint64_t a = 0;  // e.g. generation
  std::uint64_t b = 0;  // e.g. individual
  std::uint64_t c = 0;  // e.g. scenario
};

class Stream {
 public:
  explicit Stream(const StreamKey& k) {
    // Hash the key in two chained Philox blocks: 64-bit seed as Philox key,
    // purpose and a..c as counters.
    const std::array<std::uint32_t, 2> seed_key = {static_cast<std::uint32_t>(k.seed),
                                                   static_cast<std::uint32_t>(k.seed >> 32)};
    const auto h1 = Philox4x32({static_cast<std::uint32_t>(k.purpose), static_cast<std::uint32_t>(k.a),
                                static_cast<std::uint32_t>(k.a >> 32), static_cast<std::uint32_t>(k.b)},
                               seed_key);
    id_ = Philox4x32({h1[0] ^ static_cast<std::uint32_t>(k.b >> 32), h1[1] ^ static_cast<std::uint32_t>(k.c),
                      h1[2] ^ static_cast<std::uint32_t>(k.c >> 32), h1[3]},
                     seed_key);
  }

  // Next 32 random bits.
  std::uint32_t NextU32() {
    if (used_ == 4) {
      block_ = Philox4x32({static_cast<std::uint32_t>(counter_), static_cast<std::uint32_t>(counter_ >> 32),
                           id_[2], id_[3]},
                          {id_[0], id_[1]});
      ++counter_;
      used_ = 0;
    }
    return block_[used_++];
  }
  std::uint64_t NextU64() {
    const std::uint64_t hi = NextU32();
    return (hi << 32) | NextU32();
  }
  // Uniform in [0, 1) with 53 random bits.
  double Uniform() { return static_cast<double>(NextU64() >> 11) * 0x1.0p-53; }
  // Uniform in [lo, hi).
  double Uniform(double lo, double hi) { return lo + (hi - lo) * Uniform(); }
  // Uniform integer in [0, n); n > 0. Lemire's multiply-shift (bias < 2^-32 for n < 2^32).
  std::uint32_t UniformInt(std::uint32_t n) {
    return static_cast<std::uint32_t>((std::uint64_t{NextU32()} * n) >> 32);
  }
  // Standard normal by Box-Muller (no cached second value, so a draw count is
  // a function of the call count only).
  double Normal() {
    const double u1 = 1.0 - Uniform();  // (0, 1]
    const double u2 = Uniform();
    return std::sqrt(-2.0 * std::log(u1)) * std::cos(6.283185307179586 * u2);
  }
  double Normal(double mean, double sigma) { return mean + sigma * Normal(); }

  // Number of 4-word blocks consumed; with the key, the complete state.
  std::uint64_t blocks_used() const { return counter_; }

 private:
  std::array<std::uint32_t, 4> id_{};
  std::array<std::uint32_t, 4> block_{};
  std::uint64_t counter_ = 0;
  int used_ = 4;
};

}  // namespace flctune
