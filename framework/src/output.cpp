#include "kernel/output.hpp"

#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <random>
#include <stdexcept>
#include <system_error>

#include <unistd.h>

namespace fs = std::filesystem;

namespace hevsim::kernel {

static std::string unique_suffix() {
  std::random_device rd;
  return std::to_string(::getpid()) + "-" + std::to_string(rd() % 1000000u);
}

std::string check_output_dir(const std::string& final_dir, bool force) {
  std::error_code ec;
  if (fs::exists(final_dir, ec)) {
    if (!fs::is_directory(final_dir, ec)) return "output path '" + final_dir + "' exists and is not a directory";
    if (!fs::is_empty(final_dir, ec) && !force)
      return "output directory '" + final_dir + "' exists and is not empty; choose another or pass --force to replace it";
  }
  return "";
}

AtomicDir::AtomicDir(const std::string& final_dir, bool force) : final_(fs::absolute(final_dir).lexically_normal().string()), force_(force) {
  if (!final_.empty() && final_.back() == '/') final_.pop_back();
  const std::string err = check_output_dir(final_, force);
  if (!err.empty()) throw std::invalid_argument(err);
  fs::path p(final_);
  std::error_code ec;
  fs::create_directories(p.parent_path(), ec);
  if (ec) throw std::runtime_error("cannot create folder '" + p.parent_path().string() + "': " + ec.message());
  tmp_ = (p.parent_path() / ("." + p.filename().string() + ".tmp-" + unique_suffix())).string();
  fs::create_directory(tmp_, ec);
  if (ec) throw std::runtime_error("cannot create temporary folder '" + tmp_ + "': " + ec.message());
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
    std::FILE* f = std::fopen(tmp.c_str(), "wb");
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
    } else if (force_) {
      fs::path p(final_);
      old = (p.parent_path() / ("." + p.filename().string() + ".old-" + unique_suffix())).string();
      fs::rename(final_, old, ec);
      if (ec) throw std::runtime_error("cannot move old output '" + final_ + "' aside: " + ec.message());
    } else {
      throw std::runtime_error("output directory '" + final_ + "' appeared during the run; results left in '" + tmp_ + "'");
    }
  }
  fs::rename(tmp_, final_, ec);
  if (ec) throw std::runtime_error("cannot rename '" + tmp_ + "' to '" + final_ + "': " + ec.message());
  committed_ = true;
  if (!old.empty()) fs::remove_all(old, ec);
}

}  // namespace hevsim::kernel
