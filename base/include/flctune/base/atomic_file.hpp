// Write a whole file atomically: nothing on disk is ever half-written.
//
// Protocol: write "<path>.tmp.<pid>" in the same directory (so rename stays on
// one file system), fsync it, rename it over <path>, fsync the directory.
// A crash at any point leaves either the old file or the new one, never a
// mix; readers never see a partial file. Used for every output of flctune:
// exported rule sets, traces, reports, checkpoints.
#pragma once

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <stdexcept>
#include <string>

namespace flctune {

namespace atomic_file_detail {
[[noreturn]] inline void Fail(const std::string& what, const std::string& action, int error) {
  throw std::runtime_error(what + ": " + action + " (" + std::strerror(error) + ")");
}
inline std::string DirectoryOf(const std::string& path) {
  const auto slash = path.find_last_of('/');
  if (slash == std::string::npos) return ".";
  return slash == 0 ? std::string("/") : path.substr(0, slash);
}
}  // namespace atomic_file_detail

// Replaces `path` by the text `produce` writes: produce(write) calls
// write(const char* data, std::size_t size) any number of times, so a large
// file (a log of many generations) is written without first being built as
// one string. Throws std::runtime_error naming the path and the failing
// step; on failure (in a write or in produce) the temp file is removed and
// `path` is unchanged.
template <class Produce>
void WriteFileAtomicWith(const std::string& path, Produce&& produce) {
  using atomic_file_detail::Fail;
  const std::string temp = path + ".tmp." + std::to_string(static_cast<long>(::getpid()));
  const int fd = ::open(temp.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd < 0) Fail(path, "cannot create " + temp, errno);
  const auto write_all = [&](const char* data, std::size_t size) {
    std::size_t written = 0;
    while (written < size) {
      const ssize_t n = ::write(fd, data + written, size - written);
      if (n < 0) {
        if (errno == EINTR) continue;
        Fail(path, "write failed", errno);
      }
      written += static_cast<std::size_t>(n);
    }
  };
  try {
    produce(write_all);
  } catch (...) {
    ::close(fd);
    ::unlink(temp.c_str());
    throw;
  }
  if (::fsync(fd) != 0) {
    const int e = errno;
    ::close(fd);
    ::unlink(temp.c_str());
    Fail(path, "fsync failed", e);
  }
  if (::close(fd) != 0) {
    const int e = errno;
    ::unlink(temp.c_str());
    Fail(path, "close failed", e);
  }
  if (::rename(temp.c_str(), path.c_str()) != 0) {
    const int e = errno;
    ::unlink(temp.c_str());
    Fail(path, "rename from " + temp + " failed", e);
  }
  // The rename is durable only once the directory entry is on disk.
  const std::string dir = atomic_file_detail::DirectoryOf(path);
  const int dfd = ::open(dir.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (dfd < 0) return;  // the file is in place; only durability of the entry is unconfirmed
  const int rc = ::fsync(dfd);
  const int e = errno;
  ::close(dfd);
  if (rc != 0 && e != EINVAL) Fail(dir, "directory fsync failed", e);  // EINVAL: no dir fsync on this fs
}

// Replaces `path` by `contents` (WriteFileAtomicWith with one write).
inline void WriteFileAtomic(const std::string& path, const std::string& contents) {
  WriteFileAtomicWith(path, [&](const auto& write) { write(contents.data(), contents.size()); });
}

}  // namespace flctune
