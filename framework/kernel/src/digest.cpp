// Digests of resolved sections (kernel/digest.hpp).
#include "kernel/digest.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <hevsim/files.hpp>
#include <hevsim/limits.hpp>
#include <hevsim/text.hpp>

#include "kernel/recording.hpp"

namespace fs = std::filesystem;

namespace hevsim::kernel {
namespace {

/// A scalar as the digest reads it: a file it names by size and contents, a number by its
/// shortest round-trip text, anything else as written.
std::string scalar_text(const std::string& text) {
  if (!text.empty() && text[0] == '/') {
    std::error_code ec;
    if (fs::is_regular_file(text, ec)) {
      std::string content, error;
      // Why the data-file limit: the plugins that named the file have read it within it already.
      if (read_regular_file(text, limits::kDataFileBytes, "data files", content, error)) {
        char buf[40];
        std::snprintf(buf, sizeof buf, "%016llx",
                      static_cast<unsigned long long>(fnv1a64(content.data(), content.size())));
        return "file:" + std::to_string(content.size()) + ":" + buf;
      }
    }
  }
  double x = 0;
  if (Value::scalar(text, {}).parse_double(x) && std::isfinite(x)) return format_exact(x);
  return text;
}

void canonical(const Value& v, std::string& out) {
  switch (v.kind()) {
    case Value::Kind::null:
      out += "~";
      return;
    case Value::Kind::scalar: {
      const std::string t = scalar_text(v.text());
      out += std::to_string(t.size()) + "'" + t;  // length-prefixed: no text can fake a structure
      return;
    }
    case Value::Kind::sequence:
      out += "[";
      for (const Value& it : v.items()) {
        canonical(it, out);
        out += ",";
      }
      out += "]";
      return;
    case Value::Kind::map: {
      std::vector<const Value::Entry*> entries;
      for (const auto& e : v.entries())
        if (e.key.rfind("initial_", 0) != 0) entries.push_back(&e);
      std::sort(entries.begin(), entries.end(), [](const auto* a, const auto* b) { return a->key < b->key; });
      out += "{";
      for (const auto* e : entries) {
        out += std::to_string(e->key.size()) + "'" + e->key + ":";
        canonical(e->value, out);
        out += ",";
      }
      out += "}";
      return;
    }
  }
}

}  // namespace

std::string section_digest(const Value& section) {
  std::string text;
  canonical(section, text);
  char buf[20];
  std::snprintf(buf, sizeof buf, "%016llx", static_cast<unsigned long long>(fnv1a64(text.data(), text.size())));
  return buf;
}

std::vector<std::pair<std::string, std::string>> plant_digests(const Value& resolved) {
  std::vector<std::pair<std::string, std::string>> out;
  for (const char* key : {"simulation", "vehicle", "powertrain", "battery"})
    if (const Value* s = resolved.find(key)) out.push_back({key, section_digest(*s)});
  return out;
}

}  // namespace hevsim::kernel
