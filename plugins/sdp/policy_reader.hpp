#pragma once
// Private to the policy file's reader (policy_read.cpp: the header; policy_check.cpp: the arrays
// and their values): the header's lines and the located failures.
#include <cmath>
#include <hevsim/diagnostics.hpp>
#include <hevsim/files.hpp>
#include <hevsim/value.hpp>
#include <map>
#include <string>
#include <vector>

#include "policy_arrays.hpp"

namespace hevsim_sdp::detail {

using hevsim::ConfigError;
using hevsim::excerpt;
using hevsim::Mark;

/// One header line: its number, the key, the rest and the rest's column.
struct Line {
  int no = 0;
  std::string key, rest;
  int col = 1;
};

class Reader {
 public:
  Reader(std::string path, const std::string& bytes) : path_(std::move(path)), bytes_(bytes) {}

  [[noreturn]] void fail(int line, int col, const std::string& what) const {
    throw ConfigError(Mark{path_, line, col}, "policy", what);
  }
  /// At the line's value; an array's line names the array ("array value_kwh: ...").
  [[noreturn]] void fail(const Line& l, const std::string& what) const {
    const std::string who = l.key == "array" ? "array " + l.rest.substr(0, l.rest.find(' ')) : l.key;
    fail(l.no, l.col, excerpt(who, 60) + ": " + what);
  }

  /// The header's lines, up to `end`; header_end_ the offset just after it.
  std::vector<Line> lines() {
    std::vector<Line> out;
    std::size_t at = 0;
    int no = 0;
    for (;;) {
      if (at >= bytes_.size() || at >= limits::kPolicyHeaderBytes)
        fail(no > 0 ? no : 1, 1,
             at >= limits::kPolicyHeaderBytes
                 ? "no 'end' line within the first " + hevsim::format_bytes(limits::kPolicyHeaderBytes) +
                       " (the header's limit): not a policy file"
                 : "the file ends inside the header (no 'end' line): truncated");
      const std::size_t nl = bytes_.find('\n', at);
      if (nl == std::string::npos || nl - at > limits::kPolicyHeaderBytes) {
        at = bytes_.size();
        continue;
      }
      ++no;
      Line l;
      l.no = no;
      const std::string text = bytes_.substr(at, nl - at);
      at = nl + 1;
      const std::size_t sp = text.find(' ');
      l.key = text.substr(0, sp);
      l.rest = sp == std::string::npos ? "" : text.substr(sp + 1);
      l.col = static_cast<int>(l.key.size()) + 2;
      if (no == 1 && l.key != kPolicyMagic)
        fail(1, 1,
             "not an SDP policy file (the first line is '" + excerpt(text, 40) + "', not '" + kPolicyMagic + " " +
                 std::to_string(kPolicyVersion) + "')");
      if (l.key == "end") break;
      out.push_back(std::move(l));
    }
    header_end_ = at;
    end_line_ = no;
    return out;
  }

  static std::vector<std::string> words(const std::string& s) {
    std::vector<std::string> w;
    std::size_t i = 0;
    while (i < s.size()) {
      const std::size_t j = s.find(' ', i);
      w.push_back(s.substr(i, j == std::string::npos ? std::string::npos : j - i));
      if (j == std::string::npos) break;
      i = j + 1;
    }
    return w;
  }
  double number(const Line& l, const std::string& text) const {
    double x = 0;
    if (!hevsim::Value::scalar(text, {}).parse_double(x) || !std::isfinite(x))
      fail(l, "expected a finite number (got '" + excerpt(text) + "')");
    return x;
  }
  std::size_t count(const Line& l, const std::string& text, std::size_t max) const {
    std::int64_t x = 0;
    if (!hevsim::Value::scalar(text, {}).parse_int(x) || x < 0 || static_cast<std::uint64_t>(x) > max)
      fail(l, "expected a whole number 0 .. " + std::to_string(max) + " (got '" + excerpt(text) + "')");
    return static_cast<std::size_t>(x);
  }
  std::vector<double> numbers(const Line& l) const {
    std::vector<double> v;
    if (l.rest.empty()) return v;
    for (const auto& w : words(l.rest)) v.push_back(number(l, w));
    return v;
  }
  std::vector<double> ascending(const Line& l) const {
    const std::vector<double> v = numbers(l);
    for (std::size_t i = 1; i < v.size(); ++i)
      if (!(v[i] > v[i - 1])) fail(l, "the edges must be strictly ascending");
    return v;
  }
  static std::string unescape(const std::string& s) {
    std::string out;
    for (std::size_t i = 0; i < s.size(); ++i) {
      if (s[i] != '\\' || i + 1 >= s.size()) {
        out += s[i];
      } else if (s[i + 1] == 'n') {
        out += '\n';
        ++i;
      } else if (s[i + 1] == 'x' && i + 3 < s.size()) {
        out += static_cast<char>(std::stoi(s.substr(i + 2, 2), nullptr, 16));
        i += 3;
      } else {
        out += s[i + 1];
        ++i;
      }
    }
    return out;
  }

  const std::string& path() const { return path_; }
  std::size_t header_end() const { return header_end_; }
  int end_line() const { return end_line_; }
  const std::string& bytes() const { return bytes_; }

 private:
  std::string path_;
  const std::string& bytes_;
  std::size_t header_end_ = 0;
  int end_line_ = 0;
};

/// Reads the declared arrays (sizes against the file first) and checks every value.
void read_arrays(const Reader& r, const std::map<std::string, Line>& arrays, Policy& p);

}  // namespace hevsim_sdp::detail
