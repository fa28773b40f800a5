#pragma once
/// Text of numbers and of untrusted input: the one number formatter (files and messages),
/// short printable excerpts, UTF-8 checks.
#include <charconv>
#include <cmath>
#include <cstddef>
#include <hevsim/export.hpp>
#include <hevsim/limits.hpp>
#include <string>

HEVSIM_SDK_API_BEGIN
namespace hevsim {

/// Characters put_number() writes at most.
constexpr std::size_t kNumberChars = 32;

/// A number for files (JSON, CSV, YAML, --set text): the shortest text that reads back to the same
/// double (std::to_chars in printf's %g style: "0.0005", "1.5e-07"), whole numbers of magnitude
/// below 1e15 as plain integers ("2800", "100000"; "0" for -0). Writes at most kNumberChars characters at `p` (no
/// terminator) and returns the end. The value must be finite. Inline: the time-series writer calls it per cell.
inline char* put_number(char* p, double v) {
  // Why the fast path: whole numbers below 1e5 (zeros, modes, gears, counts) are most of a series'
  // cells.
  if (v > -1e5 && v < 1e5) {
    const int i = static_cast<int>(v);
    if (static_cast<double>(i) == v) {
      if (i == 0) {  // also -0
        *p = '0';
        return p + 1;
      }
      return std::to_chars(p, p + kNumberChars, i).ptr;
    }
  }
  // Why whole numbers as integers: an integer parameter refuses "1e+05", and people read "100000".
  if (std::fabs(v) < 1e15 && v == std::floor(v))
    return std::to_chars(p, p + kNumberChars, static_cast<long long>(v)).ptr;
  return std::to_chars(p, p + kNumberChars, v, std::chars_format::general).ptr;
}

/// put_number() as a string.
std::string format_exact(double v);

/// A number for people (messages, tables, logs): `digits` significant digits without trailing
/// zeros, as printf's %.*g ("26.54162395", "0.5"); "nan", "inf" and "-inf" as such.
std::string format_number(double v, int digits = 10);

/// A short printable excerpt of untrusted text (file content, a key, a value) for a message: at
/// most `max_chars` characters (UTF-8 sequences kept whole), control bytes and invalid UTF-8 as
/// \xNN, "..." appended when cut. Why: an error must never echo a file it was pointed at.
std::string excerpt(const std::string& text, std::size_t max_chars = limits::kExcerptChars);

/// True when `s` is well-formed UTF-8 (no overlong forms, surrogates or code points above
/// U+10FFFF); otherwise false with the offset of the first bad byte in `first_bad`.
bool is_valid_utf8(const std::string& s, std::size_t* first_bad = nullptr);

/// Length in bytes of the well-formed UTF-8 sequence starting at s[i], or 0 when the bytes there
/// are not one.
std::size_t utf8_sequence_length(const std::string& s, std::size_t i);

}  // namespace hevsim
HEVSIM_SDK_API_END
