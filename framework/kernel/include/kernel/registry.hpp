#pragma once
// Kernel-private: loads plugin libraries with Boost.DLL, checks their manifest, keeps a type table.
#include <hevsim/plugin.hpp>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "kernel/export.hpp"

HEVSIM_KERNEL_API_BEGIN
namespace hevsim::kernel {

struct TypeInfo {
  // Why first: members are destroyed in reverse order, and the spec's binders are code in the
  // library, so the library handle must be released last.
  std::shared_ptr<const void> library_handle;
  std::string role, type, help, library;
  ParamSpec spec;
  std::unique_ptr<PluginBase> (*create)(const Value&, Context&) = nullptr;
  void (*check)(const Value&, SpecChecker&) = nullptr;
};

class Registry {
 public:
  Registry();
  ~Registry();
  Registry(const Registry&) = delete;
  Registry& operator=(const Registry&) = delete;

  /// Loads every plugin library (lib*.so) in `dir`; a missing folder is skipped when !required.
  /// Throws PluginError for a library that cannot be used.
  void load_dir(const std::string& dir, bool required, const std::string& origin);
  /// Loads one library file.
  void load_library(const std::string& file);
  /// Built-in folder (relative to the executable) then HEVSIM_PLUGIN_PATH.
  void load_default();
  /// Registers a type made by the host process itself (no library; `library` names the host), e.g.
  /// the Python module's strategy.python. Throws PluginError when the name is taken or malformed.
  void add_builtin(TypeInfo info);

  const TypeInfo* find(const std::string& type) const;
  /// Sorted type names, of one role or all.
  std::vector<std::string> types(const std::string& role = "") const;
  const std::vector<std::string>& searched_dirs() const { return dirs_; }
  const std::map<std::string, TypeInfo>& all() const { return types_; }
  /// The kernel roles in loop order, then the component roles of the loaded types, sorted.
  std::vector<std::string> roles() const;

 private:
  std::map<std::string, TypeInfo> types_;
  std::vector<std::string> dirs_;
  std::vector<std::string> loaded_files_;
};

}  // namespace hevsim::kernel
HEVSIM_KERNEL_API_END
