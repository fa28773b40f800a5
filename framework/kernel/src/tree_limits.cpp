// The limits of every configuration value tree (kernel/tree_limits.hpp).
#include "kernel/tree_limits.hpp"

#include <hevsim/files.hpp>
#include <hevsim/text.hpp>

#include "kernel/limits.hpp"

namespace hevsim::kernel {
namespace {

std::string shortened(const std::string& path) { return path.size() > 60 ? path.substr(0, 60) + "..." : path; }

std::string count(std::size_t n) { return std::to_string(n); }

}  // namespace

TreeSource TreeSource::yaml() {
  return {"YAML nodes (each use of an alias counts its whole anchored value)",
          "a scenario or matrix file needs far fewer", "an alias inside its own anchor, `&a [*a]`, nests forever"};
}

TreeSource TreeSource::python() {
  return {"values", "a scenario needs far fewer", "a list or dict that contains itself nests forever"};
}

TreeSource TreeSource::scenario() {
  TreeSource s = yaml();
  s.node_hint = "a scenario's files and --set values count together, and need far fewer";
  return s;
}

void TreeBudget::fail(const Mark& at, const std::string& path, const std::string& message) const {
  throw ConfigError(at, shortened(path), message);
}

void TreeBudget::node(const Mark& at, const std::string& path, std::size_t depth, std::size_t bytes) {
  if (++nodes_ > limits::kValueNodes)
    fail(at, path, "more than " + count(limits::kValueNodes) + " " + source_.nodes + "; " + source_.node_hint);
  if (depth > limits::kValueDepth)
    fail(at, path,
         "maps and lists nested more than " + count(limits::kValueDepth) + " levels deep (" + source_.depth_hint + ")");
  text(at, path, bytes);
}

void TreeBudget::text(const Mark& at, const std::string& path, std::size_t bytes) {
  bytes_ += bytes;
  if (bytes_ > limits::kValueBytes)
    fail(at, path,
         "more than " + format_bytes(static_cast<double>(limits::kValueBytes)) +
             " of text (scalars, keys and their source names) in one tree; " + source_.node_hint);
}

void TreeBudget::items(const Mark& at, const std::string& path, std::size_t n, bool map) {
  if (n > limits::kValueItems)
    fail(at, path,
         std::string(map ? "a map of " : "a list of ") + count(n) + (map ? " keys" : " items") +
             ", more than the limit of " + count(limits::kValueItems) +
             " (data of that size belongs in a data file, such as a CSV the section names)");
}

void TreeBudget::string(const Mark& at, const std::string& path, std::size_t bytes, bool key, bool at_least) {
  if (bytes > limits::kValueStringBytes)
    fail(at, path,
         std::string(key ? "a key of " : "a string of ") + (at_least ? "at least " : "") +
             format_bytes(static_cast<double>(bytes)) + ", more than the limit of " +
             format_bytes(static_cast<double>(limits::kValueStringBytes)));
}

}  // namespace hevsim::kernel
