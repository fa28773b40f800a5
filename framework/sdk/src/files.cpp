#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <hevsim/files.hpp>

namespace hevsim {
namespace {

const char* kind_of(mode_t m) {
  if (S_ISDIR(m)) return "a directory";
  if (S_ISFIFO(m)) return "a FIFO";
  if (S_ISCHR(m)) return "a character device";
  if (S_ISBLK(m)) return "a block device";
  if (S_ISSOCK(m)) return "a socket";
  return "not a regular file";
}

// Messages name the file as "'path' is ..." or, with an empty `path` (the message is already
// located at the file), just "is ...".
std::string subject(const std::string& path) { return path.empty() ? "" : "'" + path + "' "; }

std::string not_regular(const std::string& path, mode_t m) {
  if (S_ISDIR(m)) return subject(path) + "is a directory, not a file";
  return subject(path) + "is " + kind_of(m) + ", not a regular file";
}

std::string too_big(const std::string& path, double bytes, std::size_t max_bytes, const std::string& what) {
  return subject(path) + "is " + format_bytes(bytes) + ", more than the limit of " +
         format_bytes(static_cast<double>(max_bytes)) + " for " + what;
}

std::string cannot(const char* verb, const std::string& path, int err) {
  return std::string("cannot ") + verb + " file " + (path.empty() ? "" : "'" + path + "' ") + "(" + std::strerror(err) +
         ")";
}

/// Opens `path` without blocking (O_NONBLOCK: opening a FIFO with no writer would wait forever)
/// and checks that it is a regular file of at most max_bytes; returns the descriptor or -1.
int open_checked(const std::string& path, std::size_t max_bytes, const std::string& what, std::string& error,
                 off_t& size, bool name_path) {
  const std::string shown = name_path ? path : std::string();
  // Why stat first: open() on a FIFO or a tape device can itself block or have side effects.
  struct stat st {};
  if (::stat(path.c_str(), &st) != 0) {
    error = cannot("open", shown, errno);
    return -1;
  }
  if (!S_ISREG(st.st_mode)) {
    error = not_regular(shown, st.st_mode);
    return -1;
  }
  const int fd = ::open(path.c_str(), O_RDONLY | O_NONBLOCK | O_CLOEXEC);
  if (fd < 0) {
    error = cannot("open", shown, errno);
    return -1;
  }
  // Why fstat again: the path may have been replaced between stat() and open().
  if (::fstat(fd, &st) != 0 || !S_ISREG(st.st_mode)) {
    error = not_regular(shown, st.st_mode);
    ::close(fd);
    return -1;
  }
  if (static_cast<unsigned long long>(st.st_size) > max_bytes) {
    error = too_big(shown, static_cast<double>(st.st_size), max_bytes, what);
    ::close(fd);
    return -1;
  }
  size = st.st_size;
  return fd;
}

}  // namespace

std::string format_bytes(double b) {
  char buf[32];
  if (b < 1024)
    std::snprintf(buf, sizeof buf, "%.0f B", b);
  else if (b < 1024.0 * 1024)
    std::snprintf(buf, sizeof buf, "%.3g KiB", b / 1024);
  else if (b < 1024.0 * 1024 * 1024)
    std::snprintf(buf, sizeof buf, "%.3g MiB", b / (1024.0 * 1024));
  else
    std::snprintf(buf, sizeof buf, "%.3g GiB", b / (1024.0 * 1024 * 1024));
  return buf;
}

bool read_regular_file(const std::string& path, std::size_t max_bytes, const std::string& what, std::string& out,
                       std::string& error, bool name_path) {
  off_t size = 0;
  const int fd = open_checked(path, max_bytes, what, error, size, name_path);
  const std::string shown = name_path ? path : std::string();
  if (fd < 0) return false;
  out.clear();
  out.reserve(static_cast<std::size_t>(size));
  char buf[65536];
  for (;;) {
    const ssize_t n = ::read(fd, buf, sizeof buf);
    if (n < 0) {
      if (errno == EINTR) continue;
      error = cannot("read", shown, errno);
      ::close(fd);
      return false;
    }
    if (n == 0) break;
    // Why checked while reading: a file that grows after fstat() is still cut at the limit.
    if (out.size() + static_cast<std::size_t>(n) > max_bytes) {
      error = too_big(shown, static_cast<double>(out.size() + static_cast<std::size_t>(n)), max_bytes, what);
      ::close(fd);
      return false;
    }
    out.append(buf, static_cast<std::size_t>(n));
  }
  ::close(fd);
  return true;
}

std::string check_regular_file(const std::string& path, std::size_t max_bytes, const std::string& what,
                               bool name_path) {
  std::string error;
  off_t size = 0;
  const int fd = open_checked(path, max_bytes, what, error, size, name_path);
  if (fd >= 0) ::close(fd);
  return error;
}

}  // namespace hevsim
