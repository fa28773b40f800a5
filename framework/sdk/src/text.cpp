#include <cstdio>
#include <hevsim/text.hpp>

namespace hevsim {

std::string format_exact(double v) {
  char b[kNumberChars];
  return std::string(b, put_number(b, v));
}

std::string format_number(double v, int digits) {
  if (std::isnan(v)) return "nan";
  if (std::isinf(v)) return v > 0 ? "inf" : "-inf";
  char b[64];
  const auto r = std::to_chars(b, b + sizeof b, v, std::chars_format::general,
                               digits < 1    ? 1
                               : digits > 17 ? 17
                                             : digits);
  return std::string(b, r.ptr);
}

std::size_t utf8_sequence_length(const std::string& s, std::size_t i) {
  const auto at = [&](std::size_t k) { return static_cast<unsigned char>(s[k]); };
  const unsigned char c = at(i);
  if (c < 0x80) return 1;
  std::size_t len = 0;
  unsigned cp = 0;
  if (c >= 0xC2 && c <= 0xDF) {
    len = 2;
    cp = c & 0x1Fu;
  } else if (c >= 0xE0 && c <= 0xEF) {
    len = 3;
    cp = c & 0x0Fu;
  } else if (c >= 0xF0 && c <= 0xF4) {
    len = 4;
    cp = c & 0x07u;
  } else
    return 0;  // continuation byte, overlong lead (C0, C1) or above U+10FFFF (F5..FF)
  if (i + len > s.size()) return 0;
  for (std::size_t k = 1; k < len; ++k) {
    if ((at(i + k) & 0xC0u) != 0x80u) return 0;
    cp = (cp << 6) | (at(i + k) & 0x3Fu);
  }
  if ((len == 3 && cp < 0x800) || (len == 4 && (cp < 0x10000 || cp > 0x10FFFF))) return 0;  // overlong / too big
  if (cp >= 0xD800 && cp <= 0xDFFF) return 0;                                               // UTF-16 surrogate
  return len;
}

bool is_valid_utf8(const std::string& s, std::size_t* first_bad) {
  for (std::size_t i = 0; i < s.size();) {
    const std::size_t n = utf8_sequence_length(s, i);
    if (n == 0) {
      if (first_bad) *first_bad = i;
      return false;
    }
    i += n;
  }
  return true;
}

namespace {
/// C1 controls (U+0080..U+009F) and the bidirectional overrides and isolates (U+202A..U+202E,
/// U+2066..U+2069), which reorder or hide what a terminal shows.
bool invisible(const std::string& s, std::size_t i, std::size_t n) {
  const auto b = [&](std::size_t k) { return static_cast<unsigned char>(s[i + k]); };
  if (n == 2) return b(0) == 0xC2 && b(1) < 0xA0;
  if (n == 3 && b(0) == 0xE2)
    return (b(1) == 0x80 && b(2) >= 0xAA && b(2) <= 0xAE) || (b(1) == 0x81 && b(2) >= 0xA6 && b(2) <= 0xA9);
  return false;
}
}  // namespace

std::string excerpt(const std::string& text, std::size_t max_chars) {
  std::string out;
  std::size_t chars = 0, i = 0;
  for (; i < text.size() && chars < max_chars; ++chars) {
    const unsigned char c = static_cast<unsigned char>(text[i]);
    const std::size_t n = utf8_sequence_length(text, i);
    if (n == 1 && c >= 0x20 && c != 0x7f) {
      out += static_cast<char>(c);
    } else if (n > 1 && !invisible(text, i, n)) {
      out.append(text, i, n);
    } else {
      char buf[8];
      std::snprintf(buf, sizeof buf, "\\x%02x", c);
      out += buf;
      i += 1;
      continue;
    }
    i += n;
  }
  if (i < text.size()) out += "...";
  return out;
}

}  // namespace hevsim
