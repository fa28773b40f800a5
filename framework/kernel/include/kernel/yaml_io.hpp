#pragma once
// Kernel-private: YAML text <-> hevsim::Value (the only place yaml-cpp is used).
#include <hevsim/value.hpp>
#include <string>

#include "kernel/export.hpp"
#include "kernel/tree_limits.hpp"

HEVSIM_KERNEL_API_BEGIN
namespace hevsim::kernel {

/// Loads a YAML file into a value tree with 1-based marks; rejects duplicate keys, anchors'
/// merge keys and unreadable files (ConfigError). The tree is held to the value-tree limits
/// (kernel/tree_limits.hpp): its own, or `budget`'s when given (shared by the files and --set
/// values of one scenario).
Value load_yaml_file(const std::string& path, TreeBudget* budget = nullptr);
/// Parses YAML text; `origin` names it in marks (e.g. "<--set>"); `budget` as for load_yaml_file.
Value parse_yaml_text(const std::string& text, const std::string& origin, int line = 1, int col_offset = 0,
                      TreeBudget* budget = nullptr);
/// Block-style YAML for a value tree (strings quoted where needed so they read back the same).
std::string emit_yaml(const Value& v, const std::string& header_comment = "");
/// Flow-style YAML text of a value, as --set reads it back: `2100`, `"5"`, `{type: cycle.csv, file: a.csv}`
/// (plain scalars stay as written; quoted ones and those flow context cannot hold plain are quoted).
std::string flow_yaml(const Value& v);
/// A double-quoted YAML string: `"`, `\`, newline, tab and every other control byte escaped.
std::string yaml_quote(const std::string& s);

}  // namespace hevsim::kernel
HEVSIM_KERNEL_API_END
