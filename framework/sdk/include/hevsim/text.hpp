#pragma once
/// Untrusted text in messages and outputs: short printable excerpts, UTF-8 checks.
#include <cstddef>
#include <hevsim/limits.hpp>
#include <string>

namespace hevsim {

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
