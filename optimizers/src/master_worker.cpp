#include "flctune/optimizers/master_worker.hpp"

#include <cstdio>
#include <exception>
#include <memory>
#include <stdexcept>

namespace flctune::opt {

namespace {

// Message layout (doubles; integers < 2^53 are exact):
//   [command, generation, kind, batch size B, genome length n,
//    index_0 .. index_{B-1}, genome_0 (n values) .. genome_{B-1}]
// command 1 = evaluate, 0 = release (nothing follows).
constexpr double kEvaluate = 1.0;
constexpr double kRelease = 0.0;
constexpr std::size_t kHeader = 5;

// This rank's share of a batch of `size` genomes: i % ranks == rank.
std::vector<std::size_t> Share(std::size_t size, int rank, int ranks) {
  std::vector<std::size_t> out;
  for (std::size_t i = static_cast<std::size_t>(rank); i < size; i += static_cast<std::size_t>(ranks)) out.push_back(i);
  return out;
}

// Evaluates this rank's share of a broadcast message.
std::vector<double> EvaluateShare(Problem& local, const std::vector<double>& message, int rank, int ranks) {
  const std::size_t batch = static_cast<std::size_t>(message[3]);
  const std::size_t n = static_cast<std::size_t>(message[4]);
  BatchContext context;
  context.generation = static_cast<std::uint64_t>(message[1]);
  context.kind = static_cast<BatchKind>(static_cast<std::uint32_t>(message[2]));
  Batch genomes;
  for (std::size_t i : Share(batch, rank, ranks)) {
    context.index.push_back(static_cast<std::uint64_t>(message[kHeader + i]));
    const auto begin = message.begin() + static_cast<std::ptrdiff_t>(kHeader + batch + i * n);
    genomes.emplace_back(begin, begin + static_cast<std::ptrdiff_t>(n));
  }
  if (genomes.empty()) return {};
  return local.Evaluate(genomes, context);
}

struct Shared {
  Problem local;
  Communicator* comm;
};

// The user type rank 0's Problem wraps.
struct Distributed {
  std::shared_ptr<Shared> shared;
  Bounds bounds() const { return shared->local.bounds(); }
  std::vector<double> fitness(const Batch& genomes, const BatchContext& context) const {
    Communicator& comm = *shared->comm;
    const std::size_t n = shared->local.dimension();
    std::vector<double> message = {kEvaluate, static_cast<double>(context.generation),
                                   static_cast<double>(static_cast<std::uint32_t>(context.kind)),
                                   static_cast<double>(genomes.size()), static_cast<double>(n)};
    for (std::size_t i = 0; i < genomes.size(); ++i) message.push_back(static_cast<double>(context.IndexOf(i)));
    for (const Genome& g : genomes) {
      if (g.size() != n) throw std::invalid_argument("DistributedProblem: a genome has the wrong length");
      message.insert(message.end(), g.begin(), g.end());
    }
    comm.Broadcast(message, 0);
    const std::vector<double> mine = EvaluateShare(shared->local, message, 0, comm.size());
    const std::vector<std::vector<double>> parts = comm.Gather(mine, 0);
    std::vector<double> f(genomes.size());
    for (int r = 0; r < comm.size(); ++r) {
      const std::vector<std::size_t> share = Share(genomes.size(), r, comm.size());
      const std::vector<double>& part = parts[static_cast<std::size_t>(r)];
      if (part.size() != share.size()) throw std::runtime_error("DistributedProblem: a worker returned the wrong count");
      for (std::size_t k = 0; k < share.size(); ++k) f[share[k]] = part[k];
    }
    return f;
  }
};

}  // namespace

Problem DistributedProblem(const Problem& local, Communicator& comm) {
  if (comm.rank() != 0) throw std::logic_error("DistributedProblem: call on rank 0 only (the others ServeEvaluations)");
  auto shared = std::make_shared<Shared>(Shared{local, &comm});
  Problem p(Distributed{shared}, local.name());
  p.set_threads(local.threads());
  return p;
}

void ServeEvaluations(Problem& local, Communicator& comm) {
  if (comm.rank() == 0) throw std::logic_error("ServeEvaluations: rank 0 is the master");
  for (;;) {
    std::vector<double> message;
    comm.Broadcast(message, 0);
    if (message.empty() || message[0] == kRelease) return;
    std::vector<double> mine;
    try {
      mine = EvaluateShare(local, message, comm.rank(), comm.size());
    } catch (const std::exception& e) {
      std::fprintf(stderr, "flctune worker %d: %s\n", comm.rank(), e.what());
      std::fflush(stderr);
      comm.Abort(1);
    }
    comm.Gather(mine, 0);
  }
}

void ReleaseWorkers(Communicator& comm) {
  std::vector<double> message = {kRelease};
  comm.Broadcast(message, 0);
}

}  // namespace flctune::opt
