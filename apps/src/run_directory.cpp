#include "flctune/apps/run_directory.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <fstream>
#include <sstream>
#include <stdexcept>

#include "campaign_internal.hpp"
#include "flctune/base/error.hpp"
#include "flctune/optimizers/checkpoint.hpp"
#include "flctune/optimizers/state.hpp"

namespace flctune::apps {
namespace {

// opt::ParseCheckpoint's std::runtime_error "path[:line]: message" as a
// located ParseError (the line kept, the path not repeated).
[[noreturn]] void Relocate(const std::string& path, const std::string& what) {
  std::string rest = what.rfind(path, 0) == 0 ? what.substr(path.size()) : ": " + what;
  int line = 0;
  if (rest.size() > 1 && rest[0] == ':' && rest[1] >= '0' && rest[1] <= '9') {
    std::size_t end = 1;
    while (end < rest.size() && rest[end] >= '0' && rest[end] <= '9') ++end;
    line = std::stoi(rest.substr(1, end - 1));
    rest = rest.substr(end);
  }
  if (rest.rfind(": ", 0) == 0) rest = rest.substr(2);
  throw ParseError(path, line, rest);
}

void RequireInteger(const nlohmann::json& j, const char* key) {
  if (!j.contains(key) || !j.at(key).is_number_integer()) {
    throw std::invalid_argument(std::string(key) + ": expected an integer");
  }
}

}  // namespace

nlohmann::json ParseCampaignCheckpoint(const std::string& text, const std::string& path, bool verify_checksum) {
  nlohmann::json j;
  try {
    j = opt::ParseCheckpoint(text, path, verify_checksum);
  } catch (const std::runtime_error& e) {
    Relocate(path, e.what());
  }
  if (internal::StringField(j, "format") != internal::kCheckpointFormat) {
    throw ParseError(path, 0, "not a flctune campaign checkpoint (format is not \"" +
                                  std::string(internal::kCheckpointFormat) + "\")");
  }
  // Everything a resume decodes, decoded once here, so a bad field is refused
  // before any work with the file's name (not "GaState: ..." later).
  try {
    RequireInteger(j, "generation");
    if (!j.at("fingerprint").is_string()) throw std::invalid_argument("fingerprint: expected a string");
    const internal::Bookkeeping book = internal::Bookkeeping::FromJson(j.at("campaign"));
    if (j.contains("optimizer")) {
      // The optimizer's first records are in history.jsonl (checked when the
      // resume reads it); stand-ins of the number the mark counts decode the
      // rest here. The bound keeps a damaged count from allocating without
      // limit: a million generations is days of the fastest campaign.
      const std::size_t earlier = book.history.generations;
      if (earlier > 1'000'000) throw std::invalid_argument("history: " + std::to_string(earlier) + " generations");
      opt::PopulationState::FromJson(j.at("optimizer"), std::vector<opt::GenerationRecord>(earlier));
    }
  } catch (const std::exception& e) {
    throw ParseError(path, 0, std::string("not a usable campaign checkpoint: ") + e.what());
  }
  return j;
}

nlohmann::json ReadCampaignCheckpoint(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw ParseError(path, 0, "cannot open the checkpoint");
  std::ostringstream os;
  os << in.rdbuf();
  return ParseCampaignCheckpoint(os.str(), path);
}

void RunDirectoryLock::Acquire(const std::string& dir) {
  Release();
  const std::string file = dir + "/.lock";
  const int fd = ::open(file.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
  if (fd < 0) {
    throw std::runtime_error(dir + ": cannot lock the run directory (" + file + ": " + std::strerror(errno) + ")");
  }
  struct flock fl {};
  fl.l_type = F_WRLCK;
  fl.l_whence = SEEK_SET;
  if (::fcntl(fd, F_SETLK, &fl) != 0) {
    const int e = errno;
    ::close(fd);
    if (e == EACCES || e == EAGAIN) {
      const long pid = Holder(dir);
      throw std::runtime_error(dir + ": in use by process " + std::to_string(pid) +
                               " (another flctune run holds " + file + "); wait for it or stop it first");
    }
    throw std::runtime_error(dir + ": cannot lock the run directory (" + file + ": " + std::strerror(e) + ")");
  }
  // The pid in the file is for people; the lock itself is what counts.
  const std::string pid = std::to_string(static_cast<long>(::getpid())) + "\n";
  if (::ftruncate(fd, 0) == 0) {
    const ssize_t ignored = ::pwrite(fd, pid.data(), pid.size(), 0);
    (void)ignored;
  }
  fd_ = fd;
}

long RunDirectoryLock::Holder(const std::string& dir) {
  const std::string file = dir + "/.lock";
  const int fd = ::open(file.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) return 0;
  // A read-lock query works on an O_RDONLY descriptor and reports the
  // conflicting write lock. (Closing it below would drop this process's own
  // lock on the file: POSIX record locks are per process; never call Holder
  // from the process that holds the lock.)
  struct flock fl {};
  fl.l_type = F_RDLCK;
  fl.l_whence = SEEK_SET;
  const int rc = ::fcntl(fd, F_GETLK, &fl);
  ::close(fd);
  if (rc != 0 || fl.l_type == F_UNLCK) return 0;
  return static_cast<long>(fl.l_pid);
}

void RunDirectoryLock::Release() {
  if (fd_ >= 0) ::close(fd_);
  fd_ = -1;
}

}  // namespace flctune::apps
