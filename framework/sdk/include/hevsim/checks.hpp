#pragma once
/// Checks of plugin outputs inside the step loop, for the kernel and for plugins that drive
/// components of their own (a powertrain and its motor): every failure names the plugin, the step,
/// the time and the value, e.g.
///   plugin 'genset.map' at step 40 (t = 40 s): negative fuel power (got -2.5)
#include <cmath>
#include <cstddef>
#include <exception>
#include <hevsim/diagnostics.hpp>
#include <hevsim/export.hpp>
#include <string>
#include <utility>

HEVSIM_SDK_API_BEGIN
namespace hevsim {

/// A plugin's output broke the loop's contract, or a plugin threw inside the loop. Its text
/// already names plugin, step, time (and value); the kernel passes it on unchanged (exit 1).
class PluginFault : public RuntimeError {
 public:
  using RuntimeError::RuntimeError;
  ~PluginFault() override;
};

/// "at step k (t = ... s)".
std::string step_text(std::size_t k, double t);

/// Throws PluginFault "plugin 'P' at step k (t = ... s): WHAT (got VALUE)".
[[noreturn, gnu::noinline, gnu::cold]] void fault(const std::string& plugin, std::size_t k, double t,
                                                  const std::string& what, double value);
[[noreturn, gnu::noinline, gnu::cold]] void fault_not_finite(const std::string& plugin, std::size_t k, double t,
                                                             const char* what, double value);

/// Why always_inline and the message built out of line: loops call this several times a step.
[[gnu::always_inline]] inline void check_finite(double v, const std::string& plugin, std::size_t k, double t,
                                                const char* what) {
  if (!std::isfinite(v)) [[unlikely]]
    fault_not_finite(plugin, k, t, what, v);
}

/// The PluginFault for an exception `e` thrown by `plugin` in `call` at step k ("in step(): ...").
[[noreturn, gnu::noinline, gnu::cold]] void rethrow_as_fault(const std::string& plugin, const char* call, std::size_t k,
                                                             double t, std::exception_ptr e);

/// Runs f(); whatever it throws (but a PluginFault, passed on) becomes a PluginFault naming
/// `plugin`, `call` and the step. For a powertrain calling its components.
template <class F>
decltype(auto) guarded(const std::string& plugin, const char* call, std::size_t k, double t, F&& f) {
  try {
    return std::forward<F>(f)();
  } catch (const PluginFault&) {
    throw;
  } catch (...) {
    rethrow_as_fault(plugin, call, k, t, std::current_exception());
  }
}

}  // namespace hevsim
HEVSIM_SDK_API_END
