// Master–worker evaluation: ONE optimizer on rank 0, each of its batches
// spread over all ranks. For users who want exactly the single-process
// algorithm, faster.
//
//   every rank:  opt::Problem local(user);                  // the same problem on every rank
//   rank 0:      opt::Problem p = opt::DistributedProblem(local, comm);
//                ... any optimizer, any driver, on p ...
//                opt::ReleaseWorkers(comm);
//   other ranks: opt::ServeEvaluations(local, comm);        // returns after ReleaseWorkers
//
// Model of one p.Evaluate(batch, context) (N = comm.size()):
//   rank 0 broadcasts (context, batch)
//   rank k evaluates the genomes i with i % N == k (each with its own
//     context index, so a noisy problem keyed by (generation, index) draws
//     what it would draw in one process), with its own OpenMP threads
//   rank 0 gathers the values back into batch order.
// Every value is a pure function of (genome, context), so the returned
// vector equals local.Evaluate(batch, context) bit for bit, and an optimizer
// driven by p runs exactly as in one process: same best genome, same
// checkpoints (a run may even be resumed without MPI).
//
// Cost per batch: one broadcast of B * (n + 1) + 4 doubles (B genomes of
// length n) and one gather of B doubles. Load balance is static (i % N), so
// a batch of B genomes keeps at most B ranks busy and the slowest rank sets
// the pace.
//
// Errors: an exception in a worker's evaluation ends the job (it prints
// "flctune worker k: message" and calls comm.Abort(1)); an exception on rank
// 0 must likewise end the job (Abort) or release the workers, or they wait forever.
#pragma once

#include "flctune/optimizers/communicator.hpp"
#include "flctune/optimizers/problem.hpp"

namespace flctune::opt {

// Rank 0's view of `local` with evaluations spread over `comm` (which must
// outlive the returned Problem). Call on rank 0 only. Throws
// std::logic_error on another rank.
Problem DistributedProblem(const Problem& local, Communicator& comm);
// Workers: evaluate rank 0's batches until ReleaseWorkers. Call on ranks != 0.
void ServeEvaluations(Problem& local, Communicator& comm);
// Rank 0: lets ServeEvaluations return on every worker. Collective.
void ReleaseWorkers(Communicator& comm);

}  // namespace flctune::opt
