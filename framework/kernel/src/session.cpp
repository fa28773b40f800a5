// The run pipeline (kernel/session.hpp): load, resolve, build, check, run, write.
#include "kernel/session.hpp"

#include <array>
#include <cstdlib>
#include <filesystem>
#include <hevsim/text.hpp>
#include <stdexcept>

#include "kernel/output.hpp"
#include "kernel/paths.hpp"
#include "kernel/recording.hpp"
#include "kernel/run_checks.hpp"
#include "kernel/scenario.hpp"
#include "kernel/yaml_io.hpp"

namespace fs = std::filesystem;

namespace hevsim::kernel {

bool scenario_code_allowed_by_env() {
  const char* env = std::getenv("HEVSIM_ALLOW_SCENARIO_PLUGINS");
  return env && std::string(env) == "1";
}

Session::Session(std::string opt_in_hint) : hint_(std::move(opt_in_hint)) { reg_.load_default(); }

void Session::add_code_type(const std::string& type) {
  std::lock_guard<std::mutex> g(mu_);
  code_types_.insert(type);
}

namespace {

/// An in-memory tree with its `extends:` files (relative to the current folder) merged under it.
Value extend_tree(const Value& root, TreeBudget& budget) {
  const Value* ext = root.find("extends");
  if (!ext) return root;
  std::vector<const Value*> bases;
  if (ext->is_scalar())
    bases.push_back(ext);
  else if (ext->is_sequence())
    for (const auto& it : ext->items()) bases.push_back(&it);
  else
    throw ConfigError(ext->mark(), "extends",
                      "expected a file name or a list of file names (got " + ext->describe() + ")");
  Value merged = Value::map(root.mark());
  for (const Value* b : bases) {
    if (!b->is_scalar() || b->text().empty())
      throw ConfigError(b->mark(), "extends", "expected a file name (got " + b->describe() + ")");
    const std::string file = resolve_path(b->text(), absolute("."));
    std::error_code ec;
    if (!fs::is_regular_file(file, ec))
      throw ConfigError(b->mark(), "extends", "cannot read '" + file + "': no such file");
    deep_merge(merged, load_scenario(file, {}, &budget));
  }
  Value own = root;
  own.erase("extends");
  deep_merge(merged, own);
  merged.set_mark(root.mark());
  return merged;
}

/// Every section (a map with a `type`) of a listed type, anywhere in the tree.
void find_code_sections(const Value& v, const std::string& path, const std::set<std::string>& types,
                        const std::string& hint, Diagnostics& diags) {
  if (v.is_map()) {
    const Value* t = v.find("type");
    if (t && t->is_scalar() && types.count(t->text()))
      diags.error(t->mark(), join_path(path, "type"),
                  "'" + t->text() + "' runs code named by the scenario; allow it explicitly: " + hint);
    for (const auto& e : v.entries()) find_code_sections(e.value, join_path(path, e.key), types, hint, diags);
  } else if (v.is_sequence()) {
    for (std::size_t i = 0; i < v.items().size(); ++i)
      find_code_sections(v.items()[i], path + "[" + std::to_string(i) + "]", types, hint, diags);
  }
}

}  // namespace

Value Session::load(const ScenarioInput& in) {
  if (!in.file.empty()) return load_scenario(in.file, in.sets);
  if (!in.tree.is_map())
    throw ConfigError(in.tree.mark(), "", "a scenario must be a map (got " + in.tree.describe() + ")");
  // The in-memory tree was held to the limits as it was made (a Python dict: TreeSource::python);
  // the files it extends and the --set values count together, as for a scenario file.
  TreeBudget budget(TreeSource::scenario());
  Value merged = extend_tree(in.tree, budget);
  Diagnostics diags;
  for (const auto& s : in.sets) apply_set(merged, s, diags, &budget);
  diags.throw_if_any();
  return merged;
}

Value Session::resolve(const Value& root, const ResolveOptions& opts, const std::string& origin) {
  std::lock_guard<std::mutex> g(mu_);
  Diagnostics diags;
  const std::vector<std::string> dirs = scenario_plugin_paths(root);
  if (!opts.allow_scenario_code && !scenario_code_allowed_by_env()) {
    // Why refused by default: loading a library runs its code (constructors run before hevsim can
    // check anything), and people validate and run scenario files they were sent.
    if (!dirs.empty())
      diags.error(root.find("plugin_paths")->mark(), "plugin_paths",
                  "not loaded: plugin_paths makes hevsim run the code of every library in '" +
                      excerpt(dirs.front(), 200) + "'" +
                      (dirs.size() > 1 ? " (and " + std::to_string(dirs.size() - 1) + " more folders)" : "") +
                      "; this needs the opt-in for code named by scenarios: if you trust it, " + hint_ +
                      ", or name the folder in HEVSIM_PLUGIN_PATH");
    find_code_sections(root, "", code_types_, hint_, diags);
    diags.throw_if_any();
  } else {
    for (const auto& dir : dirs) reg_.load_dir(dir, true, origin + ": plugin_paths");
  }
  Value resolved = resolve_scenario(root, reg_, diags, opts.fragment);
  diags.throw_if_any();
  return resolved;
}

Plant Session::build(const Value& resolved, unsigned threads) {
  std::lock_guard<std::mutex> g(mu_);
  return build_plant(resolved, reg_, threads);
}

std::vector<Diagnostic> Session::check(const Plant& plant, const Value& resolved, bool trace_plausibility) const {
  return check_plant(plant, resolved, trace_plausibility);
}

Prepared Session::prepare_resolved(Value resolved, const std::string& file, const PrepareOptions& opts) {
  Prepared p;
  p.file = file.empty() ? std::string() : absolute(file);
  p.threads = opts.threads ? opts.threads : run_threads();
  p.allow_scenario_code = opts.resolve.allow_scenario_code;
  p.plant = build(resolved, p.threads);
  p.warnings = check(p.plant, resolved, opts.trace_plausibility);
  p.name = run_name(resolved, file);
  p.resolved = std::move(resolved);
  return p;
}

Prepared Session::prepare(const ScenarioInput& in, const PrepareOptions& opts) {
  const Value root = load(in);
  Value resolved = resolve(root, opts.resolve, in.file.empty() ? (in.origin.empty() ? "<tree>" : in.origin) : in.file);
  Prepared p = prepare_resolved(std::move(resolved), in.file, opts);
  p.origin = in.origin;
  return p;
}

void Session::reconfigure(Prepared& p, const std::vector<std::string>& sets) {
  Value tree = p.resolved;
  Diagnostics diags;
  TreeBudget budget(TreeSource::scenario());
  for (const auto& s : sets) apply_set(tree, s, diags, &budget);
  diags.throw_if_any();
  // The top-level sections the assignments touch.
  std::set<std::string> keys;
  for (const auto& s : sets) keys.insert(split_key_path(s.substr(0, s.find('='))).front());
  std::vector<RoleId> roles;
  for (const auto& k : keys) {
    std::size_t r = 0;
    while (r < kRoleCount && k != kKernelRoles[r].key) ++r;
    if (r == kRoleCount) {
      // Kernel settings (the time step, the output) and the rest: everything is built again.
      PrepareOptions o;
      o.resolve.allow_scenario_code = p.allow_scenario_code;
      o.threads = p.threads;
      const std::string origin = p.origin;
      p = prepare_resolved(resolve(tree, o.resolve, p.file.empty() ? origin : p.file), p.file, o);
      p.origin = origin;
      return;
    }
    roles.push_back(static_cast<RoleId>(r));
  }
  std::lock_guard<std::mutex> g(mu_);
  Plant& plant = p.plant;
  for (RoleId id : roles) {
    const RoleInfo& role = role_info(id);
    Value& sec = *tree.find(role.key);
    if (role.list) {
      Value out = Value::sequence(sec.mark());
      for (std::size_t i = 0; i < sec.items().size(); ++i)
        out.push_back(resolve_section(sec.items()[i], role.name, std::string(role.key) + "[" + std::to_string(i) + "]",
                                      reg_, diags));
      sec = out;
    } else {
      sec = resolve_section(sec, role.name, role.key, reg_, diags);
    }
  }
  diags.throw_if_any();
  // Built into a copy of the plant's parts first: a failure leaves the prepared scenario as it was.
  std::array<std::vector<Plant::Part>, kRoleCount> old;
  for (RoleId id : roles) old[static_cast<std::size_t>(id)] = std::move(plant.parts[static_cast<std::size_t>(id)]);
  try {
    for (RoleId id : roles) rebuild_role(plant, tree, id, reg_, p.threads);
    p.warnings = check_plant(plant, tree, false);
  } catch (...) {
    for (RoleId id : roles) plant.parts[static_cast<std::size_t>(id)] = std::move(old[static_cast<std::size_t>(id)]);
    throw;
  }
  p.resolved = std::move(tree);
  p.name = run_name(p.resolved, p.file);
}

RunResult Session::run(Prepared& p, const RunOutputs& out) {
  if (p.plant.procedure()) return run_procedure(p, out);
  Recording rec;
  rec.memory = out.keep_series;
  if (out.folder) rec.sink = &out.folder->timeseries(p.plant.output.step(), p.threads > 1);
  RunResult r = run_plant(p.plant, p.name, rec);
  r.summary.scenario.file = p.file;
  add_warnings(r.summary, p.warnings);
  if (out.folder) {
    out.folder->write("scenario.resolved.yaml",
                      emit_yaml(p.resolved, resolved_header(p.file.empty() ? p.origin : p.file, out.context)));
    out.folder->write("summary.json", to_json(r.summary).dump(2));
  }
  return r;
}

std::string run_name(const Value& resolved, const std::string& file) {
  if (const Value* n = resolved.find("name")) return n->text();
  return file.empty() ? std::string("scenario") : fs::path(file).stem().string();
}

std::string resolved_header(const std::string& source, const std::string& context) {
  return "Fully resolved scenario written by hevsim: every default filled in, paths absolute.\n" +
         (context.empty() ? std::string() : context + "\n") + "Source: " + source +
         "\nRun it again with: hevsim run scenario.resolved.yaml --out DIR";
}

void check_run_folder(const std::string& dir, bool force) {
  const std::string err = check_output_dir(dir, force);
  if (!err.empty()) throw InputError(err);
}

}  // namespace hevsim::kernel
