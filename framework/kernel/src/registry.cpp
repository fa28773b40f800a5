#include "kernel/registry.hpp"

#include <algorithm>
#include <boost/dll/shared_library.hpp>
#include <cstdlib>
#include <filesystem>
#include <set>

#include "kernel/paths.hpp"

namespace fs = std::filesystem;

namespace hevsim::kernel {

std::vector<std::string> Registry::roles() const {
  std::vector<std::string> out;
  for (const RoleInfo& r : kKernelRoles) out.emplace_back(r.name);
  std::set<std::string> components;
  for (const auto& kv : types_)
    if (std::find(out.begin(), out.end(), kv.second.role) == out.end()) components.insert(kv.second.role);
  out.insert(out.end(), components.begin(), components.end());
  return out;
}

namespace {
/// A kernel role, or a component role name: lower-case letters, digits and '_', starting with a letter.
bool valid_role(const std::string& role) {
  for (const RoleInfo& r : kKernelRoles)
    if (role == r.name) return true;
  if (role.empty() || role.size() > 40 || !(role[0] >= 'a' && role[0] <= 'z')) return false;
  for (char c : role)
    if (!((c >= 'a' && c <= 'z') || (c >= '0' && c <= '9') || c == '_')) return false;
  return true;
}
}  // namespace

Registry::Registry() = default;
Registry::~Registry() = default;

void Registry::load_library(const std::string& file) {
  const std::string abs = absolute(file);
  if (std::find(loaded_files_.begin(), loaded_files_.end(), abs) != loaded_files_.end()) return;
  auto lib = std::make_shared<boost::dll::shared_library>();
  try {
    // Why: rtld_now reports unresolved symbols here rather than mid-run; rtld_local keeps each
    // library's symbols to itself.
    lib->load(abs, boost::dll::load_mode::rtld_now | boost::dll::load_mode::rtld_local);
  } catch (const std::exception& e) {
    throw PluginError("plugin library '" + abs + "': cannot be loaded: " + e.what());
  }
  if (!lib->has("hevsim_plugin_manifest_v1"))
    throw PluginError(
        "plugin library '" + abs +
        "': no hevsim manifest (symbol 'hevsim_plugin_manifest_v1'); build plugins with hevsim_add_plugin()");
  using ManifestFn = const PluginManifest*();
  const PluginManifest* m = nullptr;
  try {
    m = lib->get_alias<ManifestFn>("hevsim_plugin_manifest_v1")();
  } catch (const std::exception& e) {
    throw PluginError("plugin library '" + abs + "': cannot read its manifest: " + e.what());
  }
  if (!m || m->magic != kManifestMagic)
    throw PluginError("plugin library '" + abs + "': manifest is not a hevsim manifest (bad magic)");
  if (m->abi_version != kAbiVersion)
    throw PluginError("plugin library '" + abs + "': built for plugin ABI " + std::to_string(m->abi_version) +
                      ", this hevsim uses ABI " + std::to_string(kAbiVersion) +
                      "; rebuild the plugin against this hevsim");
  if (m->manifest_size != sizeof(PluginManifest) || m->value_size != sizeof(Value))
    throw PluginError("plugin library '" + abs + "': manifest size " + std::to_string(m->manifest_size) + "/" +
                      std::to_string(m->value_size) + " differs from this hevsim's " +
                      std::to_string(sizeof(PluginManifest)) + "/" + std::to_string(sizeof(Value)) +
                      " (built against different headers); rebuild the plugin");
  if (!m->entries || m->entries->empty())
    throw PluginError("plugin library '" + abs + "': registers no plugin types (no HEVSIM_PLUGIN line)");

  std::shared_ptr<const void> handle = lib;
  std::map<std::string, TypeInfo> added;
  for (const PluginEntry& e : *m->entries) {
    const std::string type = e.type ? e.type : "";
    const std::string role = e.role ? e.role : "";
    if (!valid_role(role))
      throw PluginError("plugin library '" + abs + "': type '" + type + "' has an invalid role name '" + role +
                        "' (a kernel role or lower-case letters, digits and '_')");
    if (type.rfind(role + ".", 0) != 0 || type.size() <= role.size() + 1)
      throw PluginError("plugin library '" + abs + "': type name '" + type + "' must be '" + role + ".<name>'");
    if (added.count(type)) throw PluginError("plugin library '" + abs + "': registers type '" + type + "' twice");
    if (auto it = types_.find(type); it != types_.end())
      throw PluginError("plugin type '" + type + "' is registered twice: by '" + it->second.library + "' and by '" +
                        abs + "'");
    TypeInfo ti;
    ti.role = role;
    ti.type = type;
    ti.help = e.help ? e.help : "";
    ti.library = abs;
    try {
      ti.spec = e.spec();
    } catch (const std::exception& ex) {
      throw PluginError("plugin library '" + abs + "': spec of '" + type + "' threw: " + ex.what());
    }
    ti.create = e.create;
    ti.check = e.check;
    ti.library_handle = handle;
    added.emplace(type, std::move(ti));
  }
  for (auto& kv : added) types_.emplace(kv.first, std::move(kv.second));
  loaded_files_.push_back(abs);
}

void Registry::load_dir(const std::string& dir, bool required, const std::string& origin) {
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) {
    if (required) throw PluginError(origin + ": plugin folder '" + dir + "' does not exist");
    return;
  }
  dirs_.push_back(absolute(dir));
  std::vector<std::string> files;
  for (const auto& de : fs::directory_iterator(dir, ec)) {
    const auto name = de.path().filename().string();
    if (de.is_regular_file() && name.size() > 3 && name.compare(name.size() - 3, 3, ".so") == 0)
      files.push_back(de.path().string());
  }
  std::sort(files.begin(), files.end());
  for (const auto& f : files) load_library(f);
}

void Registry::load_default() {
  load_dir(builtin_plugin_dir(), false, "built-in plugin folder");
  if (const char* env = std::getenv("HEVSIM_PLUGIN_PATH")) {
    std::string s = env;
    std::size_t start = 0;
    while (start <= s.size()) {
      const std::size_t colon = s.find(':', start);
      const std::string d = s.substr(start, colon == std::string::npos ? std::string::npos : colon - start);
      if (!d.empty()) load_dir(d, true, "HEVSIM_PLUGIN_PATH");
      if (colon == std::string::npos) break;
      start = colon + 1;
    }
  }
}

void Registry::add_builtin(TypeInfo info) {
  if (!valid_role(info.role) || info.type.rfind(info.role + ".", 0) != 0 || info.type.size() <= info.role.size() + 1 ||
      !info.create)
    throw PluginError("built-in type '" + info.type + "': needs a valid role, the name '" + info.role +
                      ".<name>' and a create function");
  if (auto it = types_.find(info.type); it != types_.end())
    throw PluginError("plugin type '" + info.type + "' is registered twice: by '" + it->second.library + "' and by '" +
                      info.library + "'");
  std::string type = info.type;
  types_.emplace(std::move(type), std::move(info));
}

const TypeInfo* Registry::find(const std::string& type) const {
  auto it = types_.find(type);
  return it == types_.end() ? nullptr : &it->second;
}

std::vector<std::string> Registry::types(const std::string& role) const {
  std::vector<std::string> out;
  for (const auto& kv : types_)
    if (role.empty() || kv.second.role == role) out.push_back(kv.first);
  return out;
}

}  // namespace hevsim::kernel
