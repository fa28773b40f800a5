#include "kernel/paths.hpp"

#include <unistd.h>

#include <filesystem>
#include <system_error>

namespace fs = std::filesystem;

namespace hevsim::kernel {

std::string executable_dir() {
  std::error_code ec;
  fs::path p = fs::read_symlink("/proc/self/exe", ec);
  if (ec) return fs::current_path().string();
  return p.parent_path().string();
}

namespace {
std::string& prefix_override() {
  static std::string p;
  return p;
}
fs::path prefix() {
  return prefix_override().empty() ? fs::path(executable_dir()) / ".." : fs::path(prefix_override());
}
}  // namespace

void set_prefix(const std::string& p) {
  prefix_override() = p.empty() ? p : fs::absolute(p).lexically_normal().string();
}
std::string share_dir() { return (prefix() / "share" / "hevsim").lexically_normal().string(); }
std::string builtin_plugin_dir() { return (prefix() / "lib" / "hevsim" / "plugins").lexically_normal().string(); }
std::string data_dir() { return (fs::path(share_dir()) / "data").string(); }

std::string resolve_path(const std::string& p, const std::string& base) {
  fs::path path(p);
  if (path.is_relative()) path = fs::path(base) / path;
  return fs::absolute(path).lexically_normal().string();
}

std::string parent_dir(const std::string& file) {
  fs::path p = fs::absolute(fs::path(file));
  return p.parent_path().string();
}

std::string absolute(const std::string& p) { return fs::absolute(fs::path(p)).lexically_normal().string(); }

}  // namespace hevsim::kernel
