// LD_PRELOAD shim for the fault tests (run_directory_test.cpp): write(2)
// fails with ENOSPC ("No space left on device") on files whose path contains
// $FLCTUNE_ENOSPC_MATCH, once $FLCTUNE_ENOSPC_AFTER writes to such files
// have succeeded (default 0). Without FLCTUNE_ENOSPC_MATCH it only forwards.
#include <dlfcn.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <cstring>

extern "C" ssize_t write(int fd, const void* buffer, size_t size) {
  using Write = ssize_t (*)(int, const void*, size_t);
  static const Write real = reinterpret_cast<Write>(::dlsym(RTLD_NEXT, "write"));
  static const char* const match = std::getenv("FLCTUNE_ENOSPC_MATCH");
  static const long after = std::getenv("FLCTUNE_ENOSPC_AFTER") ? std::atol(std::getenv("FLCTUNE_ENOSPC_AFTER")) : 0;
  static std::atomic<long> matched{0};
  if (match != nullptr && *match != '\0' && fd > 2) {
    char link[64];
    char path[4096];
    std::snprintf(link, sizeof link, "/proc/self/fd/%d", fd);
    const ssize_t n = ::readlink(link, path, sizeof path - 1);
    if (n > 0) {
      path[n] = '\0';
      if (std::strstr(path, match) != nullptr && matched++ >= after) {
        errno = ENOSPC;
        return -1;
      }
    }
  }
  return real(fd, buffer, size);
}
