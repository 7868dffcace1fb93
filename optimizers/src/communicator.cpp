#include "flctune/optimizers/communicator.hpp"

#include <chrono>
#include <cstdlib>
#include <stdexcept>

#include "flctune/config.hpp"

#if FLCTUNE_HAVE_MPI
#include <mpi.h>
#endif

namespace flctune::opt {

void SingleProcess::Abort(int code) { std::exit(code); }

template <class F>
auto TimedCommunicator::Time(std::size_t payload, F&& f) {
  const auto t0 = std::chrono::steady_clock::now();
  struct Account {  // also on the way out of an exception
    TimedCommunicator& self;
    std::chrono::steady_clock::time_point t0;
    ~Account() { self.seconds_ += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(); }
  } account{*this, t0};
  ++calls_;
  sent_ += payload;
  return f();
}

std::vector<double> TimedCommunicator::AllGather(const std::vector<double>& mine) {
  return Time(mine.size(), [&] { return inner_.AllGather(mine); });
}
std::vector<double> TimedCommunicator::ShiftRing(const std::vector<double>& to_next) {
  return Time(to_next.size(), [&] { return inner_.ShiftRing(to_next); });
}
void TimedCommunicator::Broadcast(std::vector<double>& data, int root) {
  Time(rank() == root ? data.size() : 0, [&] { inner_.Broadcast(data, root); });
}
std::vector<std::vector<double>> TimedCommunicator::Gather(const std::vector<double>& mine, int root) {
  return Time(mine.size(), [&] { return inner_.Gather(mine, root); });
}
std::vector<std::vector<double>> TimedCommunicator::AllToAll(const std::vector<std::vector<double>>& to) {
  std::size_t payload = 0;
  for (const auto& v : to) payload += v.size();
  return Time(payload, [&] { return inner_.AllToAll(to); });
}
void TimedCommunicator::Abort(int code) {
  inner_.Abort(code);
  std::abort();  // not reached: Abort does not return
}
void TimedCommunicator::Barrier() {
  Time(0, [&] { inner_.Barrier(); });
}

bool BuiltWithMpi() { return FLCTUNE_HAVE_MPI != 0; }

bool LaunchedWithSeveralRanks() {
  // Open MPI's mpirun, MPICH's hydra and srun --mpi=pmi2 (PMI_SIZE), and
  // any srun job step (SLURM_STEP_NUM_TASKS; not SLURM_NTASKS, which a
  // batch script's own single process sees too).
  for (const char* name : {"OMPI_COMM_WORLD_SIZE", "PMI_SIZE", "SLURM_STEP_NUM_TASKS"}) {
    if (const char* v = std::getenv(name)) {
      if (std::atoi(v) > 1) return true;
    }
  }
  return false;
}

#if FLCTUNE_HAVE_MPI

namespace {

void Check(int rc, const char* what) {
  if (rc == MPI_SUCCESS) return;
  char text[MPI_MAX_ERROR_STRING];
  int length = 0;
  MPI_Error_string(rc, text, &length);
  throw std::runtime_error(std::string("MPI: ") + what + " failed: " + std::string(text, static_cast<std::size_t>(length)));
}

class MpiCommunicator final : public Communicator {
 public:
  explicit MpiCommunicator(MPI_Comm comm) : comm_(comm) {
    Check(MPI_Comm_rank(comm_, &rank_), "MPI_Comm_rank");
    Check(MPI_Comm_size(comm_, &size_), "MPI_Comm_size");
  }
  int rank() const override { return rank_; }
  int size() const override { return size_; }

  std::vector<double> AllGather(const std::vector<double>& mine) override {
    std::vector<double> all(mine.size() * static_cast<std::size_t>(size_));
    Check(MPI_Allgather(mine.data(), static_cast<int>(mine.size()), MPI_DOUBLE, all.data(), static_cast<int>(mine.size()),
                        MPI_DOUBLE, comm_),
          "MPI_Allgather");
    return all;
  }
  std::vector<double> ShiftRing(const std::vector<double>& to_next) override {
    std::vector<double> from_previous(to_next.size());
    const int next = (rank_ + 1) % size_;
    const int previous = (rank_ + size_ - 1) % size_;
    Check(MPI_Sendrecv(to_next.data(), static_cast<int>(to_next.size()), MPI_DOUBLE, next, kRingTag, from_previous.data(),
                       static_cast<int>(from_previous.size()), MPI_DOUBLE, previous, kRingTag, comm_, MPI_STATUS_IGNORE),
          "MPI_Sendrecv");
    return from_previous;
  }
  void Broadcast(std::vector<double>& data, int root) override {
    unsigned long long n = data.size();
    Check(MPI_Bcast(&n, 1, MPI_UNSIGNED_LONG_LONG, root, comm_), "MPI_Bcast");
    data.resize(static_cast<std::size_t>(n));
    Check(MPI_Bcast(data.data(), static_cast<int>(n), MPI_DOUBLE, root, comm_), "MPI_Bcast");
  }
  std::vector<std::vector<double>> Gather(const std::vector<double>& mine, int root) override {
    const int n = static_cast<int>(mine.size());
    std::vector<int> counts(static_cast<std::size_t>(size_), 0);
    Check(MPI_Gather(&n, 1, MPI_INT, counts.data(), 1, MPI_INT, root, comm_), "MPI_Gather");
    std::vector<int> offsets(static_cast<std::size_t>(size_), 0);
    int total = 0;
    for (int r = 0; r < size_; ++r) {
      offsets[static_cast<std::size_t>(r)] = total;
      total += counts[static_cast<std::size_t>(r)];
    }
    std::vector<double> flat(static_cast<std::size_t>(rank_ == root ? total : 0));
    Check(MPI_Gatherv(mine.data(), n, MPI_DOUBLE, flat.data(), counts.data(), offsets.data(), MPI_DOUBLE, root, comm_),
          "MPI_Gatherv");
    std::vector<std::vector<double>> out;
    if (rank_ != root) return out;
    for (int r = 0; r < size_; ++r) {
      const auto begin = flat.begin() + offsets[static_cast<std::size_t>(r)];
      out.emplace_back(begin, begin + counts[static_cast<std::size_t>(r)]);
    }
    return out;
  }
  std::vector<std::vector<double>> AllToAll(const std::vector<std::vector<double>>& to) override {
    if (static_cast<int>(to.size()) != size_) throw std::invalid_argument("AllToAll: one block per rank expected");
    std::vector<int> send_counts(static_cast<std::size_t>(size_)), recv_counts(static_cast<std::size_t>(size_));
    for (int r = 0; r < size_; ++r) send_counts[static_cast<std::size_t>(r)] = static_cast<int>(to[static_cast<std::size_t>(r)].size());
    Check(MPI_Alltoall(send_counts.data(), 1, MPI_INT, recv_counts.data(), 1, MPI_INT, comm_), "MPI_Alltoall");
    std::vector<int> send_offsets(static_cast<std::size_t>(size_)), recv_offsets(static_cast<std::size_t>(size_));
    std::vector<double> send, recv;
    int recv_total = 0;
    for (int r = 0; r < size_; ++r) {
      send_offsets[static_cast<std::size_t>(r)] = static_cast<int>(send.size());
      send.insert(send.end(), to[static_cast<std::size_t>(r)].begin(), to[static_cast<std::size_t>(r)].end());
      recv_offsets[static_cast<std::size_t>(r)] = recv_total;
      recv_total += recv_counts[static_cast<std::size_t>(r)];
    }
    recv.resize(static_cast<std::size_t>(recv_total));
    Check(MPI_Alltoallv(send.data(), send_counts.data(), send_offsets.data(), MPI_DOUBLE, recv.data(), recv_counts.data(),
                        recv_offsets.data(), MPI_DOUBLE, comm_),
          "MPI_Alltoallv");
    std::vector<std::vector<double>> from;
    for (int r = 0; r < size_; ++r) {
      const auto begin = recv.begin() + recv_offsets[static_cast<std::size_t>(r)];
      from.emplace_back(begin, begin + recv_counts[static_cast<std::size_t>(r)]);
    }
    return from;
  }
  void Barrier() override { Check(MPI_Barrier(comm_), "MPI_Barrier"); }
  [[noreturn]] void Abort(int code) override {
    MPI_Abort(comm_, code);
    std::exit(code);  // MPI_Abort does not return; this satisfies [[noreturn]]
  }

 private:
  static constexpr int kRingTag = 4242;
  MPI_Comm comm_;
  int rank_ = 0;
  int size_ = 1;
};

}  // namespace

MpiSession::MpiSession() {
  int initialised = 0;
  MPI_Initialized(&initialised);
  if (initialised) throw std::runtime_error("MPI: MpiSession created twice in one process");
  int provided = 0;
  Check(MPI_Init_thread(nullptr, nullptr, MPI_THREAD_FUNNELED, &provided), "MPI_Init_thread");
  // Errors come back as return codes (turned into exceptions by Check) rather
  // than killing the job from inside MPI with a message of its own.
  MPI_Comm_set_errhandler(MPI_COMM_WORLD, MPI_ERRORS_RETURN);
}

MpiSession::~MpiSession() {
  int finalised = 0;
  MPI_Finalized(&finalised);
  if (!finalised) MPI_Finalize();
}

std::unique_ptr<Communicator> MpiSession::World() const { return std::make_unique<MpiCommunicator>(MPI_COMM_WORLD); }

#else  // no MPI in this build

MpiSession::MpiSession() {
  throw std::runtime_error(
      "this flctune was built without MPI; install Open MPI (scripts/install-deps installs libopenmpi-dev) and "
      "reconfigure with -DFLCTUNE_WITH_MPI=ON");
}
MpiSession::~MpiSession() = default;
std::unique_ptr<Communicator> MpiSession::World() const { return std::make_unique<SingleProcess>(); }

#endif

}  // namespace flctune::opt
