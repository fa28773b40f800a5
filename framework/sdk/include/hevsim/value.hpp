#pragma once
/// The kernel's configuration value tree: YAML without yaml-cpp, every node with its source mark.
#include <cstdint>
#include <hevsim/diagnostics.hpp>
#include <hevsim/export.hpp>
#include <memory>
#include <string>
#include <utility>
#include <vector>

HEVSIM_SDK_API_BEGIN
namespace hevsim {

/// A configuration node: null, scalar, sequence or map (key order kept, duplicate keys rejected
/// by the reader). Scalars keep their text and are parsed strictly on request: numbers are
/// decimal (no octal, hex or leading zeros), booleans are only `true` / `false`.
class Value {
 public:
  enum class Kind { null, scalar, sequence, map };
  struct Entry;

  Value() = default;
  static Value scalar(std::string text, Mark mark, bool quoted = false);
  static Value sequence(Mark mark);
  static Value map(Mark mark);
  static Value null(Mark mark);

  Kind kind() const { return kind_; }
  bool is_null() const { return kind_ == Kind::null; }
  bool is_scalar() const { return kind_ == Kind::scalar; }
  bool is_sequence() const { return kind_ == Kind::sequence; }
  bool is_map() const { return kind_ == Kind::map; }
  const Mark& mark() const { return mark_; }
  void set_mark(Mark m) { mark_ = std::move(m); }

  /// Scalar text as written (without quotes).
  const std::string& text() const { return text_; }
  bool quoted() const { return quoted_; }

  /// Strict scalar parsing; false (and `out` untouched) when the text is not of that type.
  bool parse_double(double& out) const;
  bool parse_int(std::int64_t& out) const;
  bool parse_bool(bool& out) const;

  // Sequences.
  const std::vector<Value>& items() const { return items_; }
  std::vector<Value>& items() { return items_; }
  void push_back(Value v) { items_.push_back(std::move(v)); }

  // Maps.
  const std::vector<Entry>& entries() const { return entries_; }
  std::vector<Entry>& entries() { return entries_; }
  /// nullptr when absent.
  const Value* find(const std::string& key) const;
  Value* find(const std::string& key);
  const Entry* find_entry(const std::string& key) const;
  /// Inserts or replaces `key`, keeping its position when it exists.
  void set(const std::string& key, Value v, Mark key_mark = {});
  bool erase(const std::string& key);
  std::vector<std::string> keys() const;

  /// Short human description for diagnostics: the scalar text (a short printable excerpt, see
  /// hevsim::excerpt), or "a map", "a list", "null".
  std::string describe() const;

 private:
  Kind kind_ = Kind::null;
  Mark mark_;
  std::string text_;
  bool quoted_ = false;
  std::vector<Value> items_;
  std::vector<Entry> entries_;
};

struct Value::Entry {
  std::string key;
  Mark key_mark;
  Value value;
};

/// Joins a key path: join_path("battery", "capacity_kwh") == "battery.capacity_kwh".
std::string join_path(const std::string& parent, const std::string& child);

}  // namespace hevsim
HEVSIM_SDK_API_END
