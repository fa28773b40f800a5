#include <cctype>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <hevsim/text.hpp>
#include <hevsim/value.hpp>

namespace hevsim {

Value Value::scalar(std::string text, Mark mark, bool quoted) {
  Value v;
  v.kind_ = Kind::scalar;
  v.text_ = std::move(text);
  v.mark_ = std::move(mark);
  v.quoted_ = quoted;
  return v;
}
Value Value::sequence(Mark mark) {
  Value v;
  v.kind_ = Kind::sequence;
  v.mark_ = std::move(mark);
  return v;
}
Value Value::map(Mark mark) {
  Value v;
  v.kind_ = Kind::map;
  v.mark_ = std::move(mark);
  return v;
}
Value Value::null(Mark mark) {
  Value v;
  v.mark_ = std::move(mark);
  return v;
}

// Strict decimal grammar: [+-]? (digits [. digits?] | . digits) ([eE] [+-]? digits)?
// with no leading zero before another digit (010 is rejected: YAML 1.1 would read it as octal).
static bool decimal_syntax(const std::string& s, bool allow_fraction) {
  std::size_t i = 0, n = s.size();
  if (n == 0) return false;
  if (s[i] == '+' || s[i] == '-') ++i;
  const std::size_t int_start = i;
  while (i < n && std::isdigit(static_cast<unsigned char>(s[i]))) ++i;
  const std::size_t int_digits = i - int_start;
  if (int_digits > 1 && s[int_start] == '0') return false;
  std::size_t frac_digits = 0;
  if (i < n && s[i] == '.') {
    if (!allow_fraction) return false;
    ++i;
    const std::size_t f = i;
    while (i < n && std::isdigit(static_cast<unsigned char>(s[i]))) ++i;
    frac_digits = i - f;
  }
  if (int_digits == 0 && frac_digits == 0) return false;
  if (i < n && (s[i] == 'e' || s[i] == 'E')) {
    if (!allow_fraction) return false;
    ++i;
    if (i < n && (s[i] == '+' || s[i] == '-')) ++i;
    const std::size_t e = i;
    while (i < n && std::isdigit(static_cast<unsigned char>(s[i]))) ++i;
    if (i == e) return false;
  }
  return i == n;
}

bool Value::parse_double(double& out) const {
  if (kind_ != Kind::scalar || quoted_) return false;
  if (!decimal_syntax(text_, true)) return false;
  errno = 0;
  char* end = nullptr;
  const double d = std::strtod(text_.c_str(), &end);
  if (errno == ERANGE || !std::isfinite(d)) return false;
  out = d;
  return true;
}

bool Value::parse_int(std::int64_t& out) const {
  if (kind_ != Kind::scalar || quoted_) return false;
  if (!decimal_syntax(text_, false)) return false;
  errno = 0;
  char* end = nullptr;
  const long long i = std::strtoll(text_.c_str(), &end, 10);
  if (errno == ERANGE) return false;
  out = i;
  return true;
}

bool Value::parse_bool(bool& out) const {
  if (kind_ != Kind::scalar || quoted_) return false;
  if (text_ == "true") {
    out = true;
    return true;
  }
  if (text_ == "false") {
    out = false;
    return true;
  }
  return false;
}

const Value* Value::find(const std::string& key) const {
  const Entry* e = find_entry(key);
  return e ? &e->value : nullptr;
}
Value* Value::find(const std::string& key) {
  for (auto& e : entries_)
    if (e.key == key) return &e.value;
  return nullptr;
}
const Value::Entry* Value::find_entry(const std::string& key) const {
  for (const auto& e : entries_)
    if (e.key == key) return &e;
  return nullptr;
}
void Value::set(const std::string& key, Value v, Mark key_mark) {
  if (kind_ != Kind::map) {
    kind_ = Kind::map;
    items_.clear();
    text_.clear();
  }
  for (auto& e : entries_)
    if (e.key == key) {
      e.value = std::move(v);
      if (key_mark.line > 0) e.key_mark = std::move(key_mark);
      return;
    }
  if (key_mark.file.empty() && key_mark.line == 0) key_mark = v.mark();
  entries_.push_back(Entry{key, std::move(key_mark), std::move(v)});
}
bool Value::erase(const std::string& key) {
  for (auto it = entries_.begin(); it != entries_.end(); ++it)
    if (it->key == key) {
      entries_.erase(it);
      return true;
    }
  return false;
}
std::vector<std::string> Value::keys() const {
  std::vector<std::string> k;
  for (const auto& e : entries_) k.push_back(e.key);
  return k;
}

std::string Value::describe() const {
  switch (kind_) {
    case Kind::null:
      return "null";
    // Why an excerpt: the text may be a whole file named where a scenario was expected.
    case Kind::scalar:
      return quoted_ ? "\"" + excerpt(text_) + "\"" : excerpt(text_);
    case Kind::sequence:
      return "a list";
    case Kind::map:
      return "a map";
  }
  return "?";
}

std::string join_path(const std::string& parent, const std::string& child) {
  if (parent.empty()) return child;
  if (child.empty()) return parent;
  return parent + "." + child;
}

}  // namespace hevsim
