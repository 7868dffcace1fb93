// Checkpoints: exact JSON for optimizer states, written atomically.
//
// Format: one JSON object per file (see optimizers/README.md, "Checkpoint
// format"). Every double is a string in C99 hexadecimal floating point
// (printf "%a", e.g. "0x1.999999999999ap-4"; "inf"/"-inf" for infinities), so
// a value read back is bit-identical to the value written: resuming a run
// from a checkpoint replays the uninterrupted run exactly. Integers are JSON
// numbers (uint64 exact in nlohmann::json).
//
// Atomic write (WriteCheckpointAtomic):
//   write "<path>.tmp.<pid>" in the same directory, fsync it, rename it over
//   <path>, fsync the directory. A crash at any point leaves either the old
//   file or the new one, never a torn file.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

namespace flctune::opt {

// Exact text for a double: "%a" format; "inf", "-inf"; "nan" for NaN.
std::string EncodeDouble(double v);
// Inverse of EncodeDouble (also accepts any strtod syntax). Throws
// std::invalid_argument naming `what` when the text is not a complete number.
double DecodeDouble(const std::string& text, const std::string& what = "value");

nlohmann::json EncodeDoubles(const std::vector<double>& v);
// Throws std::invalid_argument naming `what` when j is not an array of encoded doubles.
std::vector<double> DecodeDoubles(const nlohmann::json& j, const std::string& what = "array");
nlohmann::json EncodeMatrix(const std::vector<std::vector<double>>& m);
std::vector<std::vector<double>> DecodeMatrix(const nlohmann::json& j, const std::string& what = "matrix");

// FNV-1a (64 bits) of `size` bytes, continuing from `state`: hashing a file
// piece by piece gives the hash of the whole. Start from kFnv1a64Basis.
inline constexpr std::uint64_t kFnv1a64Basis = 14695981039346656037ull;
std::uint64_t Fnv1a64(const char* data, std::size_t size, std::uint64_t state = kFnv1a64Basis);
// "fnv1a64:<16 hex digits>", the form checksums take in checkpoint files.
std::string FormatFnv1a64(std::uint64_t hash);

// "fnv1a64:<16 hex digits>": FNV-1a of j.dump() without its "checksum" key.
// The compact dump is canonical (sorted keys, round-trip numbers), so the
// text of a file parsed back hashes the same; any changed byte of a value
// (a flipped digit inside a number) changes it.
std::string CheckpointChecksum(const nlohmann::json& j);

// Writes j, plus "checksum": CheckpointChecksum(j), dumped with 1-space
// indent, to path atomically; see the model above. Throws std::runtime_error
// "path: what failed (strerror)" on any I/O error, ENOSPC included (the
// temporary file is removed and the previous file at path is untouched).
void WriteCheckpointAtomic(const std::string& path, const nlohmann::json& j);

// Parses checkpoint text read from `path` and returns the object without its
// "checksum". Throws std::runtime_error "path:line: invalid JSON: ..." for
// text that is not JSON (a truncated file), "path: not a checkpoint ..." for
// JSON that is not an object, and, with verify_checksum, "path: no checksum
// ..." or "path: checksum mismatch ..." for a file changed after it was
// written. verify_checksum = false is for the fuzz harness, which must get
// past the checksum to reach the decoders.
nlohmann::json ParseCheckpoint(const std::string& text, const std::string& path, bool verify_checksum = true);

// Reads and parses the file at `path` (ParseCheckpoint); "path: cannot open
// checkpoint" when it cannot be read.
nlohmann::json ReadCheckpoint(const std::string& path);

}  // namespace flctune::opt
