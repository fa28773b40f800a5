#pragma once
// Kernel-private: the one set of limits every configuration value tree is held to, whatever its
// source: the YAML reader (files and --set values), the tree extends: and --set merge, and the
// Python binding's dict -> Value conversion. Each converter asks the budget before it makes a
// node, fills a list or map, or copies a string, so an input beyond a limit is refused before the
// tree it would make exists (limits in kernel/limits.hpp, listed in docs/reliability.md).
#include <hevsim/value.hpp>
#include <string>

#include "kernel/export.hpp"

HEVSIM_KERNEL_API_BEGIN
namespace hevsim::kernel {

/// What a tree's nodes are called in its messages, and the hints for its commonest excess.
struct TreeSource {
  std::string nodes;       ///< "YAML nodes (each use of an alias ...)", "values"
  std::string node_hint;   ///< after the node-count and size messages ("a scenario needs far fewer")
  std::string depth_hint;  ///< after the depth message (what nests forever)
  static TreeSource yaml();
  static TreeSource python();
  static TreeSource scenario();  ///< a scenario's files (extends:) and --set values, counted together
};

/// Counts one tree against the limits while it is built; every check throws ConfigError at the
/// node's place, naming its key path (shortened) and the limit.
class TreeBudget {
 public:
  explicit TreeBudget(TreeSource source) : source_(std::move(source)) {}
  /// A node at `depth` (the root: 0) is about to be made, holding `bytes` (its scalar or key and
  /// the source names of its marks).
  void node(const Mark& at, const std::string& path, std::size_t depth, std::size_t bytes);
  /// A list (or map) of `n` items is about to be filled.
  void items(const Mark& at, const std::string& path, std::size_t n, bool map);
  /// A scalar (or key) of `bytes` is about to be copied; `at_least`: the size is a lower bound
  /// (a Python string's length in code points, checked before it is encoded).
  void string(const Mark& at, const std::string& path, std::size_t bytes, bool key, bool at_least = false);
  /// `bytes` more text (a scalar whose size was not known when its node was counted) is held.
  void text(const Mark& at, const std::string& path, std::size_t bytes);
  std::size_t nodes() const { return nodes_; }
  std::size_t bytes() const { return bytes_; }

 private:
  [[noreturn]] void fail(const Mark& at, const std::string& path, const std::string& message) const;
  TreeSource source_;
  std::size_t nodes_ = 0, bytes_ = 0;
};

}  // namespace hevsim::kernel
HEVSIM_KERNEL_API_END
