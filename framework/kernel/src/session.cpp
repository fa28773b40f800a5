#include "kernel/session.hpp"

#include <cstdlib>
#include <filesystem>
#include <stdexcept>

#include "kernel/output.hpp"
#include "kernel/paths.hpp"
#include "kernel/recording.hpp"
#include "kernel/run_checks.hpp"
#include "kernel/scenario.hpp"
#include "kernel/yaml_io.hpp"

namespace fs = std::filesystem;

namespace hevsim::kernel {

// Why one place: the CLI's --allow-plugin-paths, HEVSIM_ALLOW_SCENARIO_PLUGINS=1 and the Python
// module all decide through kernel::scenario_plugins_allowed() (scenario.cpp).
bool scenario_code_allowed_by_env() { return scenario_plugins_allowed(); }

Session::Session() { reg_.load_default(); }

void Session::add_code_type(const std::string& type) {
  std::lock_guard<std::mutex> g(mu_);
  code_types_.insert(type);
}

Value Session::load_file(const std::string& file, const std::vector<std::string>& sets) {
  return load_scenario(file, sets);
}

Value Session::load_tree(const Value& root, const std::vector<std::string>& sets) {
  if (!root.is_map()) throw ConfigError(root.mark(), "", "a scenario must be a map (got " + root.describe() + ")");
  Value merged = root;
  if (const Value* ext = root.find("extends")) {
    std::vector<const Value*> bases;
    if (ext->is_scalar())
      bases.push_back(ext);
    else if (ext->is_sequence())
      for (const auto& it : ext->items()) bases.push_back(&it);
    else
      throw ConfigError(ext->mark(), "extends",
                        "expected a file name or a list of file names (got " + ext->describe() + ")");
    merged = Value::map(root.mark());
    for (const Value* b : bases) {
      if (!b->is_scalar() || b->text().empty())
        throw ConfigError(b->mark(), "extends", "expected a file name (got " + b->describe() + ")");
      const std::string file = resolve_path(b->text(), absolute("."));
      std::error_code ec;
      if (!fs::is_regular_file(file, ec))
        throw ConfigError(b->mark(), "extends", "cannot read '" + file + "': no such file");
      deep_merge(merged, load_scenario(file, {}));
    }
    Value own = root;
    own.erase("extends");
    deep_merge(merged, own);
    merged.set_mark(root.mark());
  }
  Diagnostics diags;
  for (const auto& s : sets) apply_set(merged, s, diags);
  diags.throw_if_any();
  return merged;
}

namespace {
/// Every section (a map with a `type`) of a listed type, anywhere in the tree.
void find_code_sections(const Value& v, const std::string& path, const std::set<std::string>& types,
                        Diagnostics& diags) {
  if (v.is_map()) {
    const Value* t = v.find("type");
    if (t && t->is_scalar() && types.count(t->text()))
      diags.error(t->mark(), join_path(path, "type"),
                  "'" + t->text() +
                      "' runs code named by the scenario; allow it explicitly (HEVSIM_ALLOW_SCENARIO_PLUGINS=1, "
                      "or allow_scenario_code=True in Python)");
    for (const auto& e : v.entries()) find_code_sections(e.value, join_path(path, e.key), types, diags);
  } else if (v.is_sequence()) {
    for (std::size_t i = 0; i < v.items().size(); ++i)
      find_code_sections(v.items()[i], path + "[" + std::to_string(i) + "]", types, diags);
  }
}
}  // namespace

Value Session::resolve(const Value& root, const ResolveOptions& opts, const std::string& origin) {
  std::lock_guard<std::mutex> g(mu_);
  Diagnostics diags;
  if (!opts.allow_scenario_code) {
    if (const Value::Entry* e = root.is_map() ? root.find_entry("plugin_paths") : nullptr)
      diags.error(
          e->value.mark(), "plugin_paths",
          "loading plugin libraries named by a scenario needs an explicit opt-in (HEVSIM_ALLOW_SCENARIO_PLUGINS=1, "
          "or allow_scenario_code=True in Python)");
    find_code_sections(root, "", code_types_, diags);
    diags.throw_if_any();
  } else {
    for (const auto& dir : scenario_plugin_paths(root, true)) reg_.load_dir(dir, true, origin + ": plugin_paths");
  }
  Value resolved = resolve_scenario(root, reg_, diags, opts.fragment);
  diags.throw_if_any();
  return resolved;
}

Plant Session::build(const Value& resolved) {
  std::lock_guard<std::mutex> g(mu_);
  return build_plant(resolved, reg_);
}

std::vector<Diagnostic> Session::check(const Plant& plant, const Value& resolved, bool trace_plausibility) {
  return check_plant(plant, resolved, trace_plausibility);
}

std::string run_name(const Value& resolved, const std::string& file) {
  if (const Value* n = resolved.find("name")) return n->text();
  return file.empty() ? std::string("scenario") : fs::path(file).stem().string();
}

void check_run_folder(const std::string& dir, bool force) {
  const std::string err = check_output_dir(dir, force);
  if (!err.empty()) throw std::invalid_argument(err);
}

void write_run_folder(const std::string& dir, bool force, const Value& resolved, RunResult& r,
                      const std::string& source_file, const std::string& source_note) {
  AtomicDir out(dir, force);
  const std::string source = source_file.empty() ? source_note : absolute(source_file);
  const std::string header =
      "Fully resolved scenario written by hevsim: every default filled in, paths absolute.\n"
      "Source: " +
      source + "\nRun it again with: hevsim run scenario.resolved.yaml --out DIR";
  out.write("scenario.resolved.yaml", emit_yaml(resolved, header));
  OutputParams op;
  if (const Value* o = resolved.find("output")) op = output_spec().bind(*o);
  CsvWriter ts = CsvWriter::to_file(out.temp_path() + "/timeseries.csv", op.step());  // no copy of it in memory
  write_series(r.series, ts);
  if (!source_file.empty()) r.summary["scenario"]["file"] = absolute(source_file);
  out.write("summary.json", r.summary.dump(2));
  out.commit();
}

}  // namespace hevsim::kernel
