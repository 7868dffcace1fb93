// The few collective messages an archipelago (islands.hpp) or a master–worker
// pool (master_worker.hpp) needs, behind one small interface: MPI ranks in a
// cluster build, a single process otherwise.
//
// Model: `size()` processes ("ranks") numbered 0..size()-1 run the same
// program. Every call below is COLLECTIVE: every rank makes the same calls in
// the same order (with the same vector lengths where stated), or the program
// hangs. The island driver and the pool are written so that this holds by
// construction: decisions that could differ between ranks (stop now? did one
// rank fail?) are first made known to every rank with an AllGather.
//
//   MpiSession mpi;                                    // MPI_Init ... MPI_Finalize
//   std::unique_ptr<Communicator> world = mpi.World(); // MPI_COMM_WORLD
//   SingleProcess one;                                 // size 1, no MPI at all
//
// Payloads are doubles only: genomes and fitness values are doubles, and
// integers below 2^53 (counts, generations) travel exactly as doubles, so one
// element type keeps every message a plain contiguous buffer.
//
// Threading: calls are made from the thread that created the session (MPI is
// initialised with MPI_THREAD_FUNNELED; OpenMP regions never call it).
#pragma once

#include <memory>
#include <string>
#include <vector>

namespace flctune::opt {

class Communicator {
 public:
  virtual ~Communicator() = default;
  virtual int rank() const = 0;
  virtual int size() const = 0;

  // Every rank contributes `mine` (the SAME length on every rank); returns
  // the blocks of ranks 0, 1, ..., size()-1 concatenated.
  virtual std::vector<double> AllGather(const std::vector<double>& mine) = 0;
  // Ring shift: sends `to_next` to rank (rank+1) % size and returns what rank
  // (rank-1+size) % size sent (the SAME length on every rank). Two messages
  // per rank, whatever size() is.
  virtual std::vector<double> ShiftRing(const std::vector<double>& to_next) = 0;
  // Rank `root`'s `data` (any length) on every rank; the others' input is ignored.
  virtual void Broadcast(std::vector<double>& data, int root) = 0;
  // On `root`: every rank's `mine` (lengths may differ), in rank order. On
  // the other ranks: empty.
  virtual std::vector<std::vector<double>> Gather(const std::vector<double>& mine, int root) = 0;
  // Personalised exchange: `to[d]` (any length) goes to rank d (to.size()
  // == size()); returns what every rank s sent to this one, in rank order.
  virtual std::vector<std::vector<double>> AllToAll(const std::vector<std::vector<double>>& to) = 0;
  virtual void Barrier() = 0;
  // Ends the whole job NOW with `code` (MPI_Abort): for an error on one rank
  // that the others cannot learn of (they would wait forever in the next
  // collective). A single process simply exits.
  [[noreturn]] virtual void Abort(int code) = 0;
};

// One process: size() == 1, every collective is the identity.
class SingleProcess final : public Communicator {
 public:
  int rank() const override { return 0; }
  int size() const override { return 1; }
  std::vector<double> AllGather(const std::vector<double>& mine) override { return mine; }
  std::vector<double> ShiftRing(const std::vector<double>& to_next) override { return to_next; }
  void Broadcast(std::vector<double>&, int) override {}
  std::vector<std::vector<double>> Gather(const std::vector<double>& mine, int) override { return {mine}; }
  std::vector<std::vector<double>> AllToAll(const std::vector<std::vector<double>>& to) override { return to; }
  void Barrier() override {}
  [[noreturn]] void Abort(int code) override;
};

// Wraps another communicator and measures the wall time spent in its calls
// (sending, receiving, and waiting for the slowest rank: a collective
// returns only when every rank has arrived), for the scaling report.
class TimedCommunicator final : public Communicator {
 public:
  explicit TimedCommunicator(Communicator& inner) : inner_(inner) {}
  int rank() const override { return inner_.rank(); }
  int size() const override { return inner_.size(); }
  std::vector<double> AllGather(const std::vector<double>& mine) override;
  std::vector<double> ShiftRing(const std::vector<double>& to_next) override;
  void Broadcast(std::vector<double>& data, int root) override;
  std::vector<std::vector<double>> Gather(const std::vector<double>& mine, int root) override;
  std::vector<std::vector<double>> AllToAll(const std::vector<std::vector<double>>& to) override;
  void Barrier() override;
  [[noreturn]] void Abort(int code) override;

  double seconds() const { return seconds_; }             // total wall time inside calls
  unsigned long long calls() const { return calls_; }     // collective calls made
  unsigned long long doubles_sent() const { return sent_; }  // payload this rank contributed

 private:
  template <class F>
  auto Time(std::size_t payload, F&& f);
  Communicator& inner_;
  double seconds_ = 0.0;
  unsigned long long calls_ = 0;
  unsigned long long sent_ = 0;
};

// True when this build has MPI (FLCTUNE_WITH_MPI found Open MPI).
bool BuiltWithMpi();

// True when the environment says this process was started by an MPI launcher
// with more than one rank: OMPI_COMM_WORLD_SIZE (Open MPI's mpirun), PMI_SIZE
// (MPICH, srun --mpi=pmi2) or SLURM_STEP_NUM_TASKS (srun) > 1. Lets a program
// refuse to run N copies of a single-process job into one directory.
bool LaunchedWithSeveralRanks();

// MPI for the lifetime of the object: MPI_Init_thread(FUNNELED) in the
// constructor, MPI_Finalize in the destructor. One per process.
// Throws std::runtime_error when the build has no MPI (the message says how
// to build with it) or MPI cannot be initialised.
class MpiSession {
 public:
  MpiSession();
  ~MpiSession();
  MpiSession(const MpiSession&) = delete;
  MpiSession& operator=(const MpiSession&) = delete;
  // MPI_COMM_WORLD (valid while the session lives).
  std::unique_ptr<Communicator> World() const;
};

}  // namespace flctune::opt
