#include "kernel/yaml_io.hpp"

#include <yaml-cpp/depthguard.h>
#include <yaml-cpp/eventhandler.h>
#include <yaml-cpp/yaml.h>

#include <cstdio>
#include <cstring>
#include <hevsim/files.hpp>
#include <hevsim/limits.hpp>
#include <hevsim/text.hpp>
#include <sstream>
#include <unordered_map>

#include "kernel/limits.hpp"
#include "kernel/tree_limits.hpp"

namespace hevsim::kernel {
namespace {

Mark mark_of(const YAML::Mark& m, const std::string& file, int line_offset, int col_offset) {
  if (m.line < 0) return Mark{file, 0, 0};
  return Mark{file, m.line + 1 + line_offset, m.column + 1 + (m.line == 0 ? col_offset : 0)};
}

/// yaml-cpp's node graph -> Value tree, within the limits of every value tree (TreeBudget). Why
/// limits here: an alias is a reference in yaml-cpp's graph but a copy in the Value tree, so
/// `&a [*a]` nests forever and nested anchors expand a small file exponentially.
struct Converter {
  std::string file;
  int line_offset = 0;
  int col_offset = 0;
  Diagnostics diags;
  TreeBudget& budget;

  /// `key` (a map value's key, with its place) or nullptr; `key_bytes` what the key holds.
  Value convert(const YAML::Node& n, const std::string& path, std::size_t depth, const Mark* key = nullptr,
                std::size_t key_bytes = 0) {
    Mark mk = mark_of(n.Mark(), file, line_offset, col_offset);
    // Why the key's place: yaml-cpp marks an empty value (`cycle:`) at the next token, a line or
    // more below (past the end of the file for the last key).
    if (key && n.IsNull() && mk.line != key->line) mk = *key;
    const std::size_t text = n.IsScalar() ? n.Scalar().size() : 0;
    budget.node(mk, path, depth, key_bytes + text + mk.file.size());
    switch (n.Type()) {
      case YAML::NodeType::Null:
      case YAML::NodeType::Undefined:
        return Value::null(mk);
      case YAML::NodeType::Scalar:
        return scalar(n, mk, path);
      case YAML::NodeType::Sequence: {
        budget.items(mk, path, n.size(), false);
        Value seq = Value::sequence(mk);
        std::size_t i = 0;
        for (const auto& item : n) seq.push_back(convert(item, path + "[" + std::to_string(i++) + "]", depth + 1));
        return seq;
      }
      case YAML::NodeType::Map:
        budget.items(mk, path, n.size(), true);
        return map(n, mk, path, depth);
    }
    return Value::null(mk);
  }

  Value scalar(const YAML::Node& n, const Mark& mk, const std::string& path) {
    budget.string(mk, path, n.Scalar().size(), false);
    const std::string& tag = n.Tag();
    const bool quoted = tag == "!";
    if (!quoted && !tag.empty() && tag != "?")
      diags.error(mk, path, "YAML tags are not supported (got '" + excerpt(tag) + "')");
    if (!quoted && (n.Scalar() == "~" || n.Scalar() == "null" || n.Scalar() == "Null" || n.Scalar() == "NULL"))
      return Value::null(mk);
    return Value::scalar(n.Scalar(), mk, quoted);
  }

  Value map(const YAML::Node& n, const Mark& mk, const std::string& path, std::size_t depth) {
    Value map = Value::map(mk);
    // Why an index: a linear duplicate search made a map of 100k keys take a minute.
    std::unordered_map<std::string, std::size_t> index;
    for (auto it = n.begin(); it != n.end(); ++it) {
      // Why a copy: yaml-cpp's iterator hands out a temporary pair; a reference to its `first`
      // dangles after this statement (ASan: stack-use-after-scope).
      const YAML::Node k = it->first;
      const Mark km = mark_of(k.Mark(), file, line_offset, col_offset);
      if (!k.IsScalar()) {
        diags.error(km, path, "map keys must be plain words");
        continue;
      }
      const std::string& key = k.Scalar();
      budget.string(km, path, key.size(), true);
      const std::string child = join_path(path, key);
      if (key == "<<") {
        diags.error(km, child, "YAML merge keys ('<<') are not supported; use 'extends:'");
        continue;
      }
      auto seen = index.find(key);
      if (seen != index.end()) {
        diags.error(km, child,
                    "duplicate key '" + excerpt(key, 64) + "' (first defined at " +
                        map.entries()[seen->second].key_mark.str() + ")");
        continue;
      }
      Value v = convert(it->second, child, depth + 1, &km, key.size() + km.file.size());
      index.emplace(key, map.entries().size());
      map.entries().push_back(Value::Entry{key, km, std::move(v)});
    }
    return map;
  }
};

/// 1-based line and column of byte offset `at` in `text`.
std::pair<int, int> line_col(const std::string& text, std::size_t at) {
  int line = 1, col = 1;
  for (std::size_t i = 0; i < at && i < text.size(); ++i) {
    if (text[i] == '\n') {
      ++line;
      col = 1;
    } else if ((static_cast<unsigned char>(text[i]) & 0xC0u) != 0x80u) {
      ++col;  // columns count characters, not UTF-8 continuation bytes
    }
  }
  return {line, col};
}

/// Problems of the raw text, before yaml-cpp sees it: NUL bytes, UTF-16/32, invalid UTF-8.
void check_text(const std::string& text, const std::string& file, int line_offset, int col_offset) {
  auto at = [&](std::size_t off) {
    const auto lc = line_col(text, off);
    return Mark{file, lc.first + line_offset, lc.second + (lc.first == 1 ? col_offset : 0)};
  };
  if (text.size() > limits::kYamlFileBytes)
    throw ConfigError(at(0), "",
                      "YAML text of " + format_bytes(static_cast<double>(text.size())) + ", more than the limit of " +
                          format_bytes(static_cast<double>(limits::kYamlFileBytes)));
  if (text.size() >= 2 && ((text[0] == '\xff' && text[1] == '\xfe') || (text[0] == '\xfe' && text[1] == '\xff')))
    throw ConfigError(at(0), "", "file is UTF-16 encoded (byte-order mark FF FE or FE FF); save it as UTF-8");
  if (text.find('\0') != std::string::npos) throw ConfigError(at(0), "", "file is not text (contains NUL bytes)");
  std::size_t bad = 0;
  if (!is_valid_utf8(text, &bad))
    throw ConfigError(at(bad), "",
                      "not valid UTF-8 (byte " + excerpt(text.substr(bad, 1)) + "); YAML files are UTF-8 text");
}

/// The first tab in the indentation of a line at or before `last_line` (1-based within `text`):
/// yaml-cpp reports those as "illegal map value" or "illegal tab", often a line late.
bool find_indent_tab(const std::string& text, int last_line, int& line, int& col) {
  int ln = 1;
  std::size_t i = 0;
  while (i < text.size() && ln <= last_line) {
    std::size_t c = i;
    while (c < text.size() && (text[c] == ' ' || text[c] == '\t')) {
      if (text[c] == '\t') {
        const std::size_t eol = text.find('\n', c);
        const std::string rest = text.substr(c, eol == std::string::npos ? std::string::npos : eol - c);
        // A tab on a line that holds nothing else (or only a comment) does not indent anything.
        if (rest.find_first_not_of(" \t\r") != std::string::npos && rest[rest.find_first_not_of(" \t\r")] != '#') {
          line = ln;
          col = static_cast<int>(c - i) + 1;
          return true;
        }
        break;
      }
      ++c;
    }
    const std::size_t eol = text.find('\n', i);
    if (eol == std::string::npos) break;
    i = eol + 1;
    ++ln;
  }
  return false;
}

/// Line (1-based) of the `---` or `...` marker that ends the first document before `before_line`.
int document_marker_line(const std::string& text, int before_line) {
  std::istringstream is(text);
  std::string l;
  int ln = 0, found = 0;
  bool content = false;
  while (std::getline(is, l) && ln < before_line) {
    ++ln;
    const bool marker = (l.rfind("---", 0) == 0 || l.rfind("...", 0) == 0) &&
                        (l.size() == 3 || l[3] == ' ' || l[3] == '\t' || l[3] == '\r');
    if (marker && content) return ln;
    if (marker) found = ln;
    if (!marker && l.find_first_not_of(" \t\r") != std::string::npos && l[l.find_first_not_of(" \t\r")] != '#')
      content = true;
  }
  return found ? found : before_line;
}

/// Where each of the first few documents of a stream starts, from yaml-cpp's event parser, without
/// building nodes. Why not YAML::LoadAll: yaml-cpp 0.7 neither consumes nor rejects a token that
/// cannot start a node (a `,`, `]` or `}` in block context, alone or after an anchor or a tag), so
/// LoadAll collects empty documents at the same place forever, growing without bound (yaml-cpp
/// issue 1040, fixed upstream after 0.8). Here a document that starts where the previous one
/// started is a syntax error at that place, and at most three documents are ever asked for. The
/// text is then parsed a second time by YAML::Load (yaml-cpp builds nodes only through its own
/// builder, which is not public); scenario and matrix files are a few kB, within kYamlFileBytes.
struct DocumentStarts : YAML::EventHandler {
  std::vector<YAML::Mark> starts;
  void OnDocumentStart(const YAML::Mark& m) override { starts.push_back(m); }
  void OnDocumentEnd() override {}
  void OnNull(const YAML::Mark&, YAML::anchor_t) override {}
  void OnAlias(const YAML::Mark&, YAML::anchor_t) override {}
  void OnScalar(const YAML::Mark&, const std::string&, YAML::anchor_t, const std::string&) override {}
  void OnSequenceStart(const YAML::Mark&, const std::string&, YAML::anchor_t, YAML::EmitterStyle::value) override {}
  void OnSequenceEnd() override {}
  void OnMapStart(const YAML::Mark&, const std::string&, YAML::anchor_t, YAML::EmitterStyle::value) override {}
  void OnMapEnd() override {}
};

Value parse(const std::string& text, const std::string& file, int line_offset, int col_offset, TreeBudget* shared) {
  check_text(text, file, line_offset, col_offset);
  std::vector<YAML::Node> docs;
  try {
    DocumentStarts probe;
    {
      std::istringstream is(text);
      YAML::Parser parser(is);
      while (probe.starts.size() < 3 && parser.HandleNextDocument(probe)) {
        const std::size_t k = probe.starts.size();
        if (k >= 2 && probe.starts[k - 1].pos == probe.starts[k - 2].pos) {
          const YAML::Mark& m = probe.starts[k - 1];
          const std::string what = m.pos >= 0 && static_cast<std::size_t>(m.pos) < text.size()
                                       ? excerpt(text.substr(static_cast<std::size_t>(m.pos), 1))
                                       : std::string("?");
          throw ConfigError(mark_of(m, file, line_offset, col_offset), "",
                            "YAML syntax error: unexpected '" + what + "' where a value should begin");
        }
      }
    }
    if (probe.starts.size() > 1) {
      const int second = probe.starts[1].line >= 0 ? probe.starts[1].line + 1 : 1 << 30;
      const int ln = document_marker_line(text, second);
      throw ConfigError(Mark{file, ln + line_offset, 1}, "",
                        "a second YAML document begins here; hevsim reads one document per file (remove the '---' "
                        "or split the file)");
    }
    if (!probe.starts.empty()) docs.push_back(YAML::Load(text));
  } catch (const YAML::DeepRecursion& e) {
    throw ConfigError(mark_of(e.mark, file, line_offset, col_offset), "",
                      "maps and lists nested more than " + std::to_string(limits::kValueDepth) + " levels deep");
  } catch (const YAML::Exception& e) {
    Mark m = mark_of(e.mark, file, line_offset, col_offset);
    int tl = 0, tc = 0;
    if (find_indent_tab(text, e.mark.line + 1, tl, tc))
      throw ConfigError(Mark{file, tl + line_offset, tc + (tl == 1 ? col_offset : 0)}, "",
                        "tab character in indentation (YAML indents with spaces only)");
    throw ConfigError(m, "", "YAML syntax error: " + e.msg);
  }
  TreeBudget own(TreeSource::yaml());
  Converter c{file, line_offset, col_offset, {}, shared ? *shared : own};
  Value v = docs.empty() ? Value::null(Mark{file, 1 + line_offset, 1}) : c.convert(docs[0], "", 0);
  c.diags.throw_if_any();
  return v;
}

}  // namespace

Value load_yaml_file(const std::string& path, TreeBudget* budget) {
  std::string text, err;
  if (!read_regular_file(path, limits::kYamlFileBytes, "YAML files", text, err, false))
    throw ConfigError(Mark{path, 0, 0}, "", err);
  Value v = parse(text, path, 0, 0, budget);
  if (v.is_null()) throw ConfigError(Mark{path, 1, 1}, "", "file is empty (expected a YAML map)");
  return v;
}

Value parse_yaml_text(const std::string& text, const std::string& origin, int line, int col_offset,
                      TreeBudget* budget) {
  return parse(text, origin, line - 1, col_offset, budget);
}

namespace {

bool needs_quotes(const std::string& s) {
  if (s.empty()) return true;
  static const char* special = ":#{}[],&*!|>'\"%@`";
  if (std::strchr(" -?", s[0]) || s.back() == ' ') return true;
  for (char c : s)
    if (std::strchr(special, c) || c == '\n' || c == '\t') return true;
  // Why this list: YAML 1.1 readers (PyYAML) read these plain words as booleans, null or (`=`) a
  // value key; `<<` is a merge key.
  static const char* words[] = {"true", "false", "yes",  "no",    "on",  "off", "null", "~",   "y",    "n",
                                "Y",    "N",     "True", "False", "Yes", "No",  "On",   "Off", "Null", "NULL",
                                "TRUE", "FALSE", "YES",  "NO",    "ON",  "OFF", "=",    "<<"};
  for (const char* w : words)
    if (s == w) return true;
  // Anything that looks numeric must be quoted to stay a string.
  Value v = Value::scalar(s, {});
  double d;
  if (v.parse_double(d)) return true;
  if (std::isdigit(static_cast<unsigned char>(s[0])) || s[0] == '.' || s[0] == '+') return true;
  return false;
}

}  // namespace

std::string yaml_quote(const std::string& s) {
  std::string out = "\"";
  for (char c : s) {
    if (c == '"' || c == '\\') out += '\\';
    if (c == '\n') {
      out += "\\n";
      continue;
    }
    if (c == '\t') {
      out += "\\t";
      continue;
    }
    if (static_cast<unsigned char>(c) < 0x20 || c == 0x7f) {
      char buf[8];
      std::snprintf(buf, sizeof buf, "\\x%02x", static_cast<unsigned char>(c));
      out += buf;
      continue;
    }
    out += c;
  }
  return out + "\"";
}

namespace {

/// A scalar that flow context (`{a: x, b: [y]}`) can hold unquoted and reads back as the same text.
bool plain_in_flow(const std::string& t) {
  if (t.empty()) return false;
  for (char c : t)
    if (c == ',' || c == '{' || c == '}' || c == '[' || c == ']' || c == '#' || c == '"' || c == '\'' ||
        static_cast<unsigned char>(c) < 0x20 || c == 0x7f)
      return false;
  if (t.find(": ") != std::string::npos || t.back() == ':' || t.front() == ' ' || t.back() == ' ') return false;
  const char f = t.front();
  return !(f == '&' || f == '*' || f == '!' || f == '|' || f == '>' || f == '%' || f == '@' || f == '`' || f == '?' ||
           (f == '-' && t.size() > 1 && t[1] == ' '));
}

/// A number as written in the scenario, rewritten (same digits, same value) so that YAML 1.1
/// readers (PyYAML) and YAML 1.2 readers both read a float: a digit before the point, a point,
/// a signed exponent. `1e+01` -> `1.0e+01`, `1e-4` -> `1.0e-4`, `-.5` -> `-0.5`, `2E3` -> `2.0e+3`.
/// Integers stay as they are. Why: PyYAML reads `1e+01` and `1e-4` as strings.
std::string yaml_number(const std::string& t) {
  if (t.find_first_of(".eE") == std::string::npos) return t;
  const std::size_t e = t.find_first_of("eE");
  std::string mant = t.substr(0, e), exp = e == std::string::npos ? "" : t.substr(e + 1);
  std::size_t sign = (!mant.empty() && (mant[0] == '-' || mant[0] == '+')) ? 1 : 0;
  if (mant.size() > sign && mant[sign] == '.') mant.insert(sign, "0");
  if (mant.find('.') == std::string::npos) mant += ".0";
  if (e == std::string::npos) return mant;
  if (exp.empty() || (exp[0] != '+' && exp[0] != '-')) exp.insert(0, "+");
  return mant + "e" + exp;
}

std::string scalar_text(const Value& v) {
  if (v.is_null()) return "null";
  if (v.quoted() || needs_quotes(v.text())) {
    // A plain scalar that parses as a number or boolean is emitted bare so it reads back the same.
    double d;
    bool b;
    if (!v.quoted() && v.parse_double(d)) return yaml_number(v.text());
    if (!v.quoted() && v.parse_bool(b)) return v.text();
    return yaml_quote(v.text());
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
    os << std::string(static_cast<std::size_t>(indent), ' ') << (needs_quotes(e.key) ? yaml_quote(e.key) : e.key)
       << ":";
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
    case Value::Kind::null:
      os << "null";
      break;
    case Value::Kind::scalar:
      os << scalar_text(v);
      break;
    case Value::Kind::map:
      if (v.entries().empty())
        os << "{}";
      else
        emit_map_body(os, v, indent);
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

std::string flow_yaml(const Value& v) {
  switch (v.kind()) {
    case Value::Kind::null:
      return "null";
    case Value::Kind::scalar:
      return (v.quoted() || !plain_in_flow(v.text())) ? yaml_quote(v.text()) : v.text();
    case Value::Kind::sequence: {
      std::string s = "[";
      for (std::size_t i = 0; i < v.items().size(); ++i) s += (i ? ", " : "") + flow_yaml(v.items()[i]);
      return s + "]";
    }
    case Value::Kind::map: {
      std::string s = "{";
      for (std::size_t i = 0; i < v.entries().size(); ++i) {
        const std::string& k = v.entries()[i].key;
        s += (i ? ", " : "") + (plain_in_flow(k) ? k : yaml_quote(k)) + ": " + flow_yaml(v.entries()[i].value);
      }
      return s + "}";
    }
  }
  return "";
}

}  // namespace hevsim::kernel
