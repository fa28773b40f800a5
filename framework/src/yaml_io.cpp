#include "kernel/yaml_io.hpp"

#include <yaml-cpp/yaml.h>

#include <cerrno>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>

namespace hevsim::kernel {
namespace {

Mark mark_of(const YAML::Mark& m, const std::string& file, int line_offset, int col_offset) {
  if (m.line < 0) return Mark{file, 0, 0};
  return Mark{file, m.line + 1 + line_offset, m.column + 1 + (m.line == 0 ? col_offset : 0)};
}

struct Converter {
  std::string file;
  int line_offset = 0;
  int col_offset = 0;
  Diagnostics diags;

  Value convert(const YAML::Node& n, const std::string& path) {
    const Mark mk = mark_of(n.Mark(), file, line_offset, col_offset);
    switch (n.Type()) {
      case YAML::NodeType::Null:
      case YAML::NodeType::Undefined: return Value::null(mk);
      case YAML::NodeType::Scalar: {
        const std::string& tag = n.Tag();
        const bool quoted = tag == "!";
        if (!quoted && !tag.empty() && tag != "?")
          diags.error(mk, path, "YAML tags are not supported (got '" + tag + "')");
        if (!quoted && (n.Scalar() == "~" || n.Scalar() == "null" || n.Scalar() == "Null" || n.Scalar() == "NULL"))
          return Value::null(mk);
        return Value::scalar(n.Scalar(), mk, quoted);
      }
      case YAML::NodeType::Sequence: {
        Value seq = Value::sequence(mk);
        std::size_t i = 0;
        for (const auto& item : n) seq.push_back(convert(item, path + "[" + std::to_string(i++) + "]"));
        return seq;
      }
      case YAML::NodeType::Map: {
        Value map = Value::map(mk);
        for (auto it = n.begin(); it != n.end(); ++it) {
          // Why a copy: yaml-cpp's iterator hands out a temporary pair; a reference to its `first`
          // dangles after this statement (ASan: stack-use-after-scope).
          const YAML::Node k = it->first;
          const Mark km = mark_of(k.Mark(), file, line_offset, col_offset);
          if (!k.IsScalar()) {
            diags.error(km, path, "map keys must be plain words");
            continue;
          }
          const std::string key = k.Scalar();
          const std::string child = join_path(path, key);
          if (key == "<<") {
            diags.error(km, child, "YAML merge keys ('<<') are not supported; use 'extends:'");
            continue;
          }
          if (const Value::Entry* prev = map.find_entry(key)) {
            diags.error(km, child, "duplicate key '" + key + "' (first defined at " + prev->key_mark.str() + ")");
            continue;
          }
          Value v = convert(it->second, child);
          map.entries().push_back(Value::Entry{key, km, std::move(v)});
        }
        return map;
      }
    }
    return Value::null(mk);
  }
};

Value parse(const std::string& text, const std::string& file, int line_offset, int col_offset) {
  YAML::Node root;
  try {
    root = YAML::Load(text);
  } catch (const YAML::Exception& e) {
    Mark m = mark_of(e.mark, file, line_offset, col_offset);
    std::string msg = e.msg;
    throw ConfigError(m, "", "YAML syntax error: " + msg);
  }
  Converter c{file, line_offset, col_offset, {}};
  Value v = c.convert(root, "");
  c.diags.throw_if_any();
  return v;
}

}  // namespace

Value load_yaml_file(const std::string& path) {
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec)) throw ConfigError(Mark{path, 0, 0}, "", "is a directory, not a YAML file");
  std::ifstream in(path, std::ios::binary);
  if (!in) throw ConfigError(Mark{path, 0, 0}, "", std::string("cannot open file (") + std::strerror(errno) + ")");
  std::ostringstream ss;
  ss << in.rdbuf();
  const std::string text = ss.str();
  if (text.find('\0') != std::string::npos) throw ConfigError(Mark{path, 1, 1}, "", "file is not text (contains NUL bytes)");
  Value v = parse(text, path, 0, 0);
  if (v.is_null()) throw ConfigError(Mark{path, 1, 1}, "", "file is empty (expected a YAML map)");
  return v;
}

Value parse_yaml_text(const std::string& text, const std::string& origin, int line, int col_offset) {
  return parse(text, origin, line - 1, col_offset);
}

namespace {

bool needs_quotes(const std::string& s) {
  if (s.empty()) return true;
  static const char* special = ":#{}[],&*!|>'\"%@`";
  if (std::strchr(" -?", s[0]) || s.back() == ' ') return true;
  for (char c : s)
    if (std::strchr(special, c) || c == '\n' || c == '\t') return true;
  static const char* words[] = {"true", "false", "yes", "no", "on", "off", "null", "~", "y", "n",
                                "True", "False", "Yes", "No", "On", "Off", "Null", "NULL", "TRUE", "FALSE"};
  for (const char* w : words)
    if (s == w) return true;
  // Anything that looks numeric must be quoted to stay a string.
  Value v = Value::scalar(s, {});
  double d;
  if (v.parse_double(d)) return true;
  if (std::isdigit(static_cast<unsigned char>(s[0])) || s[0] == '.' || s[0] == '+') return true;
  return false;
}

std::string quote(const std::string& s) {
  std::string out = "\"";
  for (char c : s) {
    if (c == '"' || c == '\\') out += '\\';
    if (c == '\n') { out += "\\n"; continue; }
    if (c == '\t') { out += "\\t"; continue; }
    out += c;
  }
  return out + "\"";
}

std::string scalar_text(const Value& v) {
  if (v.is_null()) return "null";
  if (v.quoted() || needs_quotes(v.text())) {
    // A plain scalar that parses as a number or boolean is emitted bare so it reads back the same.
    double d;
    bool b;
    if (!v.quoted() && (v.parse_double(d) || v.parse_bool(b))) return v.text();
    return quote(v.text());
  }
  return v.text();
}

bool is_flow_list(const Value& v) {
  if (!v.is_sequence() || v.items().empty()) return false;
  for (const auto& it : v.items())
    if (!it.is_scalar() && !it.is_null()) return false;
  return true;
}

void emit(std::ostringstream& os, const Value& v, int indent);

void emit_map_body(std::ostringstream& os, const Value& v, int indent) {
  for (const auto& e : v.entries()) {
    os << std::string(static_cast<std::size_t>(indent), ' ') << (needs_quotes(e.key) ? quote(e.key) : e.key) << ":";
    const Value& c = e.value;
    if (c.is_map() && !c.entries().empty()) {
      os << "\n";
      emit_map_body(os, c, indent + 2);
    } else if (c.is_sequence() && !c.items().empty() && !is_flow_list(c)) {
      os << "\n";
      emit(os, c, indent + 2);
    } else {
      os << " ";
      emit(os, c, indent);
      os << "\n";
    }
  }
}

void emit(std::ostringstream& os, const Value& v, int indent) {
  switch (v.kind()) {
    case Value::Kind::null: os << "null"; break;
    case Value::Kind::scalar: os << scalar_text(v); break;
    case Value::Kind::map:
      if (v.entries().empty()) os << "{}";
      else emit_map_body(os, v, indent);
      break;
    case Value::Kind::sequence:
      if (v.items().empty()) {
        os << "[]";
      } else if (is_flow_list(v)) {
        os << "[";
        for (std::size_t i = 0; i < v.items().size(); ++i) os << (i ? ", " : "") << scalar_text(v.items()[i]);
        os << "]";
      } else {
        for (const auto& it : v.items()) {
          os << std::string(static_cast<std::size_t>(indent), ' ') << "-";
          if (it.is_map() && !it.entries().empty()) {
            // First entry on the dash line, the rest indented under it.
            std::ostringstream inner;
            emit_map_body(inner, it, indent + 2);
            std::string s = inner.str();
            os << " " << s.substr(static_cast<std::size_t>(indent + 2));
          } else {
            os << " ";
            emit(os, it, indent + 2);
            os << "\n";
          }
        }
      }
      break;
  }
}

}  // namespace

std::string emit_yaml(const Value& v, const std::string& header_comment) {
  std::ostringstream os;
  if (!header_comment.empty()) {
    std::istringstream hs(header_comment);
    std::string line;
    while (std::getline(hs, line)) os << "# " << line << "\n";
  }
  emit(os, v, 0);
  std::string s = os.str();
  if (s.empty() || s.back() != '\n') s += "\n";
  return s;
}

}  // namespace hevsim::kernel
