#include "kernel/output.hpp"

#include <unistd.h>

#include <cerrno>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <hevsim/diagnostics.hpp>
#include <hevsim/files.hpp>
#include <random>
#include <stdexcept>
#include <system_error>

namespace fs = std::filesystem;

namespace hevsim::kernel {
namespace {

std::string unique_suffix() {
  std::random_device rd;
  return std::to_string(::getpid()) + "-" + std::to_string(rd() % 1000000u);
}

std::string host_name() {
  char h[256] = {};
  if (::gethostname(h, sizeof h - 1) != 0) return "?";
  return h;
}

bool all_digits(const std::string& s) { return !s.empty() && s.find_first_not_of("0123456789") == std::string::npos; }

/// Parses "PID-N" (the unique suffix); false when it is not one.
bool parse_suffix(const std::string& s, long& pid) {
  const std::size_t dash = s.find('-');
  if (dash == std::string::npos || !all_digits(s.substr(0, dash)) || !all_digits(s.substr(dash + 1)) || dash > 9)
    return false;
  pid = std::stol(s.substr(0, dash));
  return pid > 0;
}

bool process_gone(long pid) { return ::kill(static_cast<pid_t>(pid), 0) != 0 && errno == ESRCH; }

/// The "host: ..." line of a marker file, or "".
std::string marker_host(const fs::path& dir) {
  std::string text, err;
  if (!read_regular_file((dir / kOutputMarker).string(), 4096, "marker files", text, err)) return "";
  const std::size_t at = text.find("\nhost: ");
  if (at == std::string::npos) return "";
  const std::size_t end = text.find('\n', at + 7);
  return text.substr(at + 7, end == std::string::npos ? std::string::npos : end - at - 7);
}

}  // namespace

std::string output_marker_text(const std::string& what) {
  return "hevsim output folder (" + what + "); hevsim --force / --resume may replace it\nhost: " + host_name() +
         "\npid: " + std::to_string(::getpid()) + "\n";
}

bool is_hevsim_output(const std::string& dir) {
  std::error_code ec;
  return fs::symlink_status(fs::path(dir) / kOutputMarker, ec).type() == fs::file_type::regular;
}

std::string check_output_dir(const std::string& final_dir, bool force) {
  std::error_code ec;
  if (fs::exists(final_dir, ec)) {
    if (!fs::is_directory(final_dir, ec)) return "output path '" + final_dir + "' exists and is not a directory";
    if (!fs::is_empty(final_dir, ec)) {
      if (!force)
        return "output directory '" + final_dir +
               "' exists and is not empty; choose another or pass --force to replace it";
      if (!is_hevsim_output(final_dir))
        return "output directory '" + final_dir + "' is not a hevsim output (it has no " + kOutputMarker +
               " marker), so --force will not replace it; choose another --out or remove it yourself";
    }
  }
  return "";
}

void remove_stale_temporaries(const std::string& dir, const std::string& name) {
  std::error_code ec;
  const std::string me = host_name();
  for (const auto& e : fs::directory_iterator(dir, ec)) {
    const std::string n = e.path().filename().string();
    long pid = 0;
    bool folder = false;
    if (n.size() > 1 && n[0] == '.') {
      // .NAME.tmp-PID-N or .NAME.old-PID-N (folders)
      std::size_t at = n.rfind(".tmp-");
      if (at == std::string::npos) at = n.rfind(".old-");
      if (at == std::string::npos || at < 1 || !parse_suffix(n.substr(at + 5), pid)) continue;
      if (!name.empty() && n.substr(1, at - 1) != name) continue;
      folder = true;
    } else {
      // NAME.tmp-PID-N (files of write_file_atomic)
      const std::size_t at = n.rfind(".tmp-");
      if (at == std::string::npos || !parse_suffix(n.substr(at + 5), pid)) continue;
      if (!name.empty() && n.substr(0, at) != name) continue;
    }
    if (pid == ::getpid() || !process_gone(pid)) continue;
    const fs::file_type t = fs::symlink_status(e.path(), ec).type();
    if (folder && t == fs::file_type::directory) {
      // Why the host check: on a shared file system a PID of another host says nothing here.
      if (fs::is_empty(e.path(), ec) || (is_hevsim_output(e.path().string()) && marker_host(e.path()) == me))
        fs::remove_all(e.path(), ec);
    } else if (!folder && t == fs::file_type::regular) {
      fs::remove(e.path(), ec);
    }
  }
}

AtomicDir::AtomicDir(const std::string& final_dir, bool force)
    : final_(fs::absolute(final_dir).lexically_normal().string()), force_(force) {
  if (!final_.empty() && final_.back() == '/') final_.pop_back();
  const std::string err = check_output_dir(final_, force);
  if (!err.empty()) throw InputError(err);
  fs::path p(final_);
  std::error_code ec;
  fs::create_directories(p.parent_path(), ec);
  if (ec) throw std::runtime_error("cannot create folder '" + p.parent_path().string() + "': " + ec.message());
  remove_stale_temporaries(p.parent_path().string(), p.filename().string());
  tmp_ = (p.parent_path() / ("." + p.filename().string() + ".tmp-" + unique_suffix())).string();
  fs::create_directory(tmp_, ec);
  if (ec) throw std::runtime_error("cannot create temporary folder '" + tmp_ + "': " + ec.message());
  write(kOutputMarker, output_marker_text("written by hevsim"));
}

AtomicDir::~AtomicDir() {
  if (!committed_ && !tmp_.empty()) {
    std::error_code ec;
    fs::remove_all(tmp_, ec);
  }
}

void write_file_atomic(const std::string& path, const std::string& content) {
  const std::string tmp = path + ".tmp-" + unique_suffix();
  {
    std::FILE* f = std::fopen(tmp.c_str(), "wbx");  // x: never through an existing file or link
    if (!f) throw std::runtime_error("cannot write '" + tmp + "': " + std::strerror(errno));
    const bool ok = std::fwrite(content.data(), 1, content.size(), f) == content.size();
    // Why no fsync by default: the rename makes the file appear whole or not at all if the process
    // dies (the failure that matters here); fsync only adds power-loss durability, at a cost of tens
    // of milliseconds per file on a busy disk. HEVSIM_FSYNC=1 turns it on.
    static const bool want_sync = [] {
      const char* e = std::getenv("HEVSIM_FSYNC");
      return e && std::string(e) == "1";
    }();
    const bool flushed = std::fflush(f) == 0 && (!want_sync || ::fsync(fileno(f)) == 0);
    const bool closed = std::fclose(f) == 0;
    if (!ok || !flushed || !closed) {
      std::remove(tmp.c_str());
      throw std::runtime_error("cannot write '" + path + "': " + std::strerror(errno));
    }
  }
  std::error_code ec;
  fs::rename(tmp, path, ec);
  if (ec) {
    fs::remove(tmp, ec);
    throw std::runtime_error("cannot rename into '" + path + "': " + ec.message());
  }
}

void AtomicDir::write(const std::string& name, const std::string& content) {
  write_file_atomic((fs::path(tmp_) / name).string(), content);
}

void AtomicDir::commit() {
  std::error_code ec;
  std::string old;
  if (fs::exists(final_, ec)) {
    if (fs::is_empty(final_, ec)) {
      fs::remove(final_, ec);
    } else if (force_ && is_hevsim_output(final_)) {
      fs::path p(final_);
      old = (p.parent_path() / ("." + p.filename().string() + ".old-" + unique_suffix())).string();
      fs::rename(final_, old, ec);
      if (ec) throw std::runtime_error("cannot move old output '" + final_ + "' aside: " + ec.message());
    } else {
      committed_ = true;  // Why: the message points at the results; the destructor must keep them
      throw std::runtime_error("output directory '" + final_ + "' appeared during the run; results left in '" + tmp_ +
                               "'");
    }
  }
  fs::rename(tmp_, final_, ec);
  if (ec) throw std::runtime_error("cannot rename '" + tmp_ + "' to '" + final_ + "': " + ec.message());
  committed_ = true;
  if (!old.empty()) fs::remove_all(old, ec);
}

}  // namespace hevsim::kernel
