#include <algorithm>
#include <hevsim/checks.hpp>
#include <hevsim/diagnostics.hpp>
#include <hevsim/text.hpp>
#include <sstream>

namespace hevsim {

std::string Mark::str() const {
  std::string s = file.empty() ? std::string("<input>") : file;
  if (line > 0) {
    s += ":" + std::to_string(line);
    if (col > 0) s += ":" + std::to_string(col);
  }
  return s;
}

std::string Diagnostic::str() const {
  // Why the excerpts: paths are built from keys of the file being read, which may be anything
  // (long, with terminal control bytes); messages quote values the same way (hevsim::excerpt).
  std::string s = excerpt(mark.str(), 4096) + ": error: ";
  if (!path.empty()) s += excerpt(path, 160) + ": ";
  return s + excerpt(message, 2000);
}

static std::string join_all(const std::vector<Diagnostic>& d) {
  std::string s;
  for (const auto& x : d) {
    if (!s.empty()) s += "\n";
    s += x.str();
  }
  return s;
}

ConfigError::ConfigError(std::vector<Diagnostic> diags)
    : std::runtime_error(join_all(diags)), diags_(std::move(diags)) {}

ConfigError::ConfigError(Mark mark, std::string path, std::string message)
    : ConfigError(std::vector<Diagnostic>{Diagnostic{std::move(mark), std::move(path), std::move(message)}}) {}

ConfigError::~ConfigError() = default;
PluginError::~PluginError() = default;
InputError::~InputError() = default;
RuntimeError::~RuntimeError() = default;

void Diagnostics::error(const Mark& mark, const std::string& path, const std::string& message) {
  list_.push_back(Diagnostic{mark, path, message});
}

void Diagnostics::merge(const ConfigError& e) {
  for (const auto& d : e.diagnostics()) list_.push_back(d);
}

void Diagnostics::throw_if_any() const {
  if (!list_.empty()) throw ConfigError(list_);
}

static std::size_t edit_distance(const std::string& a, const std::string& b) {
  std::vector<std::size_t> prev(b.size() + 1), cur(b.size() + 1);
  for (std::size_t j = 0; j <= b.size(); ++j) prev[j] = j;
  for (std::size_t i = 1; i <= a.size(); ++i) {
    cur[0] = i;
    for (std::size_t j = 1; j <= b.size(); ++j) {
      const std::size_t sub = prev[j - 1] + (a[i - 1] == b[j - 1] ? 0 : 1);
      cur[j] = std::min({prev[j] + 1, cur[j - 1] + 1, sub});
      // Why: count an adjacent transposition ("hihg" vs "high") as one edit.
      if (i > 1 && j > 1 && a[i - 1] == b[j - 2] && a[i - 2] == b[j - 1]) cur[j] = std::min(cur[j], prev[j - 1]);
    }
    std::swap(prev, cur);
  }
  return prev[b.size()];
}

std::string did_you_mean(const std::string& word, const std::vector<std::string>& candidates) {
  std::string best;
  std::size_t best_d = static_cast<std::size_t>(-1);
  for (const auto& c : candidates) {
    const std::size_t d = edit_distance(word, c);
    if (d < best_d) {
      best_d = d;
      best = c;
    }
  }
  const std::size_t limit = std::max<std::size_t>(2, word.size() / 3);
  return best_d <= limit ? best : std::string();
}

}  // namespace hevsim

// ---------------------------------------------------------------------------------------------
// checks.hpp

namespace hevsim {

PluginFault::~PluginFault() = default;

std::string step_text(std::size_t k, double t) {
  return "at step " + std::to_string(k) + " (t = " + format_number(t) + " s)";
}

void fault(const std::string& plugin, std::size_t k, double t, const std::string& what, double value) {
  throw PluginFault("plugin '" + plugin + "' " + step_text(k, t) + ": " + what + " (got " + format_number(value) + ")");
}

void fault_not_finite(const std::string& plugin, std::size_t k, double t, const char* what, double value) {
  fault(plugin, k, t, std::string(what) + " is not finite", value);
}

void rethrow_as_fault(const std::string& plugin, const char* call, std::size_t k, double t, std::exception_ptr e) {
  const std::string site = "plugin '" + plugin + "' " + step_text(k, t) + " in " + call;
  try {
    std::rethrow_exception(e);
  } catch (const PluginFault&) {
    throw;
  } catch (const RuntimeError& x) {
    throw PluginFault(site + ": " + x.what());
  } catch (const ConfigError& x) {
    throw PluginFault(site + ": " + x.what());
  } catch (const std::exception& x) {
    throw PluginFault(site + ": threw " + x.what());
  } catch (...) {
    throw PluginFault(site + ": threw a non-standard exception");
  }
}

}  // namespace hevsim
