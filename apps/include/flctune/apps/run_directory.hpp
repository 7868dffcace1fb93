// What keeps a campaign's run directory sound on a cluster: the checkpoint
// as `--resume` reads it, and the advisory lock that keeps a second process
// out of a directory a run is using.
//
// Checkpoint: checkpoint.json is written by opt::WriteCheckpointAtomic
// (checksummed, atomic). ParseCampaignCheckpoint refuses, with a
// flctune::ParseError "DIR/checkpoint.json[:line]: message", every file a
// resume could go wrong on: truncated (invalid JSON, with the line), changed
// or damaged (checksum), not a campaign checkpoint (format), or with fields
// that do not decode (the campaign bookkeeping or the optimizer state).
//
// Lock: RunDirectoryLock holds a POSIX record lock (fcntl F_SETLK, write)
// on DIR/.lock for the life of the run. The kernel drops it when the
// process ends in any way (SIGKILL included), so a stale lock never blocks
// a resume. A second process is refused with the pid that holds the lock.
#pragma once

#include <string>

#include <nlohmann/json.hpp>

namespace flctune::apps {

// Parses checkpoint text read from `path` (see above) and returns it without
// its checksum. verify_checksum = false only for the fuzz harness.
// Throws flctune::ParseError(path, line, message); line 0 for problems of
// the whole file.
nlohmann::json ParseCampaignCheckpoint(const std::string& text, const std::string& path, bool verify_checksum = true);
// Reads `path` and parses it as above; ParseError(path, 0, "cannot open ...").
nlohmann::json ReadCampaignCheckpoint(const std::string& path);

class RunDirectoryLock {
 public:
  RunDirectoryLock() = default;
  RunDirectoryLock(const RunDirectoryLock&) = delete;
  RunDirectoryLock& operator=(const RunDirectoryLock&) = delete;
  ~RunDirectoryLock() { Release(); }

  // Locks `dir` (which must exist), creating DIR/.lock. Throws
  // std::runtime_error "DIR: in use by process PID (...)" when another
  // process holds it, or "DIR: cannot lock ...: strerror" when the lock
  // file cannot be created (a read-only directory).
  void Acquire(const std::string& dir);
  // The pid holding DIR's lock, or 0 when none (or DIR/.lock is absent).
  static long Holder(const std::string& dir);
  void Release();
  bool held() const { return fd_ >= 0; }

 private:
  int fd_ = -1;
};

}  // namespace flctune::apps
