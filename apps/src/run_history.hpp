// DIR/history.jsonl: the per-generation records of a campaign run (log rows
// with their incumbent, the distinct incumbents, island rows, migrations),
// appended as the run goes, so that checkpoint.json stays the same size
// however long the run is.
//
// Why a second file: the records grow by one row a generation, and a
// checkpoint that held them all (as checkpoint.json did up to version 1)
// was rebuilt as a JSON document and rewritten whole every generation, so a
// run's peak memory and its per-generation writing grew with its length
// (about 4 KB per generation on quick.toml; RESULTS.md, "## soak").
//
// Protocol:
//   - Each checkpoint names a prefix of the file: its length in bytes, its
//     FNV-1a and how many records of each kind it holds (HistoryMark, the
//     checkpoint's "campaign.history"). checkpoint.json's own checksum covers
//     the mark, and the mark's hash covers the prefix, so a changed or cut
//     history file is refused like a changed checkpoint.
//   - AppendHistory first cuts the file back to the mark (dropping what a
//     killed process appended after its last checkpoint), then appends the
//     new records and fsyncs; only then is the checkpoint that names them
//     written. A crash between the two leaves a longer file and the old
//     checkpoint, which names a prefix that is still intact.
//   - The newest log row is not appended until the run finishes: the end of
//     the run may still fill in its validation cost. It stays in the
//     checkpoint with the other records not yet in the file.
//   - One line per record, a JSON array tagged by its kind, doubles in the
//     checkpoint's exact hex form:
//       ["log", generation, evaluations, best, mean, std, validation, elapsed_s, incumbent]
//       ["incumbent", [gene, ...]]
//       ["island", generation, island, evaluations, best, mean, std, diversity]
//       ["migration", generation, island, [source, ...], received, accepted, best_received]
//       ["generation", generation, best_f, mean_f, std_f, diversity, evaluations, nonfinite, elapsed_s]
//     (the last kind: the optimizer state's own history, opt::GenerationRecord,
//     which its checkpoint JSON then leaves out: PopulationState::ToJson(k)),
//     (incumbent: the index into the incumbents of the row's incumbent; -1
//     in island runs, which do not record them).
#pragma once

#include <cstddef>
#include <cstdint>
#include <filesystem>

#include <nlohmann/json.hpp>

#include "flctune/optimizers/checkpoint.hpp"
#include "flctune/optimizers/types.hpp"

namespace flctune::apps::internal {

struct Bookkeeping;

// How much of history.jsonl a checkpoint covers.
struct HistoryMark {
  std::uint64_t bytes = 0;
  std::uint64_t hash = opt::kFnv1a64Basis;  // FNV-1a of those bytes
  std::size_t log_rows = 0;
  std::size_t incumbents = 0;
  std::size_t island_rows = 0;
  std::size_t migrations = 0;
  std::size_t generations = 0;  // optimizer records (opt::GenerationRecord)

  nlohmann::json ToJson() const;
  // Throws std::runtime_error for a mark that is not one ToJson wrote.
  static HistoryMark FromJson(const nlohmann::json& j);
};

inline constexpr const char* kHistoryFile = "history.jsonl";

// Appends to DIR/history.jsonl the records of `book` and of the optimizer's
// `generations` after book.history (all log rows and optimizer records but
// the newest, which may still change, or all of them when `book.finished`),
// fsyncs and advances book.history. Throws std::runtime_error
// "DIR/history.jsonl: what failed (strerror)" on an I/O error (ENOSPC
// included); book.history is then unchanged.
void AppendHistory(const std::filesystem::path& dir, Bookkeeping& book,
                   const std::vector<opt::GenerationRecord>& generations);

// For a resume: puts the records of the first book.history.bytes bytes of
// DIR/history.jsonl in front of the ones `book` read from the checkpoint, and
// the optimizer records in book.earlier_generations (for FromJson).
// Reads line by line (memory does not grow with the file). Throws
// std::runtime_error "DIR/history.jsonl[:line]: ..." when the file is
// missing, shorter than the mark, hashes differently, or does not hold the
// records the mark counts.
void ReadHistory(const std::filesystem::path& dir, Bookkeeping& book);

}  // namespace flctune::apps::internal
