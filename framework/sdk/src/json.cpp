#include <cctype>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <hevsim/json.hpp>
#include <hevsim/limits.hpp>
#include <hevsim/text.hpp>
#include <stdexcept>

namespace hevsim {

Json& Json::operator[](const std::string& key) {
  if (kind_ == Kind::null) kind_ = Kind::object;
  if (kind_ != Kind::object) throw std::logic_error("Json: not an object");
  for (auto& m : members_)
    if (m.first == key) return m.second;
  members_.emplace_back(key, Json());
  return members_.back().second;
}

const Json* Json::find(const std::string& key) const {
  for (const auto& m : members_)
    if (m.first == key) return &m.second;
  return nullptr;
}

const Json* Json::find_path(const std::string& dotted) const {
  const Json* cur = this;
  std::size_t start = 0;
  while (cur) {
    const std::size_t dot = dotted.find('.', start);
    const std::string part = dotted.substr(start, dot == std::string::npos ? std::string::npos : dot - start);
    cur = cur->find(part);
    if (dot == std::string::npos) return cur;
    start = dot + 1;
  }
  return nullptr;
}

void Json::push_back(Json v) {
  if (kind_ == Kind::null) kind_ = Kind::array;
  elements_.push_back(std::move(v));
}

// Why the UTF-8 check: a name taken from a file (a cycle file's stem, a scenario name) may hold
// any bytes; JSON must be UTF-8, so each byte that does not start a well-formed sequence is
// written as U+FFFD.
static void escape(std::string& out, const std::string& s) {
  out += '"';
  for (std::size_t i = 0; i < s.size(); ++i) {
    const unsigned char c = static_cast<unsigned char>(s[i]);
    if (c >= 0x80) {
      const std::size_t n = utf8_sequence_length(s, i);
      if (n == 0) {
        out += "\\ufffd";
      } else {
        out.append(s, i, n);
        i += n - 1;
      }
      continue;
    }
    switch (c) {
      case '"':
        out += "\\\"";
        break;
      case '\\':
        out += "\\\\";
        break;
      case '\n':
        out += "\\n";
        break;
      case '\t':
        out += "\\t";
        break;
      case '\r':
        out += "\\r";
        break;
      default:
        if (c < 0x20) {
          char buf[8];
          std::snprintf(buf, sizeof buf, "\\u%04x", c);
          out += buf;
        } else if (c == 0x7f) {
          out += "\\u007f";
        } else {
          out += static_cast<char>(c);
        }
    }
  }
  out += '"';
}

static void write_number(std::string& out, double d) {
  if (!std::isfinite(d)) {
    out += "null";
    return;
  }
  char buf[kNumberChars];
  out.append(buf, put_number(buf, d));
}

void Json::dump_to(std::string& out, int indent, int depth) const {
  const auto nl = [&](int d) {
    if (indent <= 0) return;
    out += '\n';
    out.append(static_cast<std::size_t>(indent * d), ' ');
  };
  switch (kind_) {
    case Kind::null:
      out += "null";
      break;
    case Kind::boolean:
      out += bool_ ? "true" : "false";
      break;
    case Kind::number:
      write_number(out, num_);
      break;
    case Kind::string:
      escape(out, str_);
      break;
    case Kind::array:
      if (elements_.empty()) {
        out += "[]";
        break;
      }
      out += '[';
      for (std::size_t i = 0; i < elements_.size(); ++i) {
        if (i) out += ',';
        nl(depth + 1);
        elements_[i].dump_to(out, indent, depth + 1);
      }
      nl(depth);
      out += ']';
      break;
    case Kind::object:
      if (members_.empty()) {
        out += "{}";
        break;
      }
      out += '{';
      for (std::size_t i = 0; i < members_.size(); ++i) {
        if (i) out += ',';
        nl(depth + 1);
        escape(out, members_[i].first);
        out += indent > 0 ? ": " : ":";
        members_[i].second.dump_to(out, indent, depth + 1);
      }
      nl(depth);
      out += '}';
      break;
  }
}

std::string Json::dump(int indent) const {
  std::string out;
  dump_to(out, indent, 0);
  if (indent > 0) out += '\n';
  return out;
}

}  // namespace hevsim
