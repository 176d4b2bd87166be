#include "awquad/io/escape.hpp"

#include <fmt/format.h>

#include "awquad/math/error.hpp"

namespace awquad::io {

namespace {

/// The length of the valid UTF-8 sequence at s[i], or 0 when it is not one.
std::size_t utf8_length(std::string_view s, std::size_t i) {
  const auto b = [&](std::size_t k) { return static_cast<unsigned char>(s[k]); };
  const unsigned c = b(i);
  if (c < 0x80) return 1;
  std::size_t n = 0;
  unsigned lo = 0x80, hi = 0xBF;  // the allowed range of the second byte
  if (c >= 0xC2 && c <= 0xDF) n = 2;
  else if (c == 0xE0) n = 3, lo = 0xA0;
  else if (c >= 0xE1 && c <= 0xEC) n = 3;
  else if (c == 0xED) n = 3, hi = 0x9F;  // no surrogates
  else if (c >= 0xEE && c <= 0xEF) n = 3;
  else if (c == 0xF0) n = 4, lo = 0x90;
  else if (c >= 0xF1 && c <= 0xF3) n = 4;
  else if (c == 0xF4) n = 4, hi = 0x8F;
  else return 0;
  if (i + n > s.size()) return 0;
  if (b(i + 1) < lo || b(i + 1) > hi) return 0;
  for (std::size_t k = 2; k < n; ++k)
    if (b(i + k) < 0x80 || b(i + k) > 0xBF) return 0;
  return n;
}

bool control(unsigned char c) { return c < 0x20 || c == 0x7f; }

/// Calls ascii(c) for each ASCII byte, text(seq) for each valid multi-byte sequence and
/// invalid() for each byte that starts no valid sequence.
template <class Ascii, class Text, class Invalid>
void each_char(std::string_view s, Ascii ascii, Text text, Invalid invalid) {
  for (std::size_t i = 0; i < s.size();) {
    const std::size_t n = utf8_length(s, i);
    if (n == 0) {
      invalid();
      ++i;
    } else if (n == 1) {
      ascii(s[i]);
      ++i;
    } else {
      text(s.substr(i, n));
      i += n;
    }
  }
}

}  // namespace

std::string valid_utf8(std::string_view s, std::string_view replacement) {
  std::string o;
  o.reserve(s.size());
  each_char(s, [&](char c) { o += c; }, [&](std::string_view t) { o += t; },
            [&] { o += replacement; });
  return o;
}

std::string gnuplot_string(std::string_view s) {
  std::string o = "'";
  each_char(
      s,
      [&](char c) {
        if (c == '\'') o += "''";
        else if (control(static_cast<unsigned char>(c))) o += ' ';
        else o += c;
      },
      [&](std::string_view t) { o += t; }, [&] { o += '?'; });
  return o + "'";
}

std::string gnuplot_comment(std::string_view s) {
  std::string o;
  o.reserve(s.size());
  each_char(
      s,
      [&](char c) {
        const bool keep = !control(static_cast<unsigned char>(c)) && c != '\\' && c != '`' &&
                          c != '\'' && c != '"' && c != '@' && c != '$';
        o += keep ? c : '_';
      },
      [&](std::string_view t) { o += t; }, [&] { o += '_'; });
  return o;
}

std::string html_text(std::string_view s) {
  std::string o;
  o.reserve(s.size());
  each_char(
      s,
      [&](char c) {
        switch (c) {
          case '&': o += "&amp;"; break;
          case '<': o += "&lt;"; break;
          case '>': o += "&gt;"; break;
          case '"': o += "&quot;"; break;
          case '\'': o += "&#39;"; break;
          case '\t':
          case '\n': o += c; break;
          default: o += control(static_cast<unsigned char>(c)) ? ' ' : c;
        }
      },
      [&](std::string_view t) { o += t; }, [&] { o += "\xEF\xBF\xBD"; });
  return o;
}

namespace {
/// A double-quoted literal with the escapes JSON and TOML basic strings share; `script_safe`
/// also writes '<' as \u003c.
std::string quoted_literal(std::string_view s, bool script_safe) {
  std::string o = "\"";
  each_char(
      s,
      [&](char c) {
        switch (c) {
          case '"': o += "\\\""; break;
          case '\\': o += "\\\\"; break;
          case '\n': o += "\\n"; break;
          case '\r': o += "\\r"; break;
          case '\t': o += "\\t"; break;
          case '\b': o += "\\b"; break;
          case '\f': o += "\\f"; break;
          default:
            if (control(static_cast<unsigned char>(c)) || (script_safe && c == '<'))
              o += fmt::format("\\u{:04x}", static_cast<unsigned>(static_cast<unsigned char>(c)));
            else
              o += c;
        }
      },
      [&](std::string_view t) { o += t; }, [&] { o += "\\ufffd"; });
  return o + "\"";
}
}  // namespace

std::string json_string(std::string_view s) { return quoted_literal(s, true); }

std::string toml_string(std::string_view s) { return quoted_literal(s, false); }

std::string csv_field(std::string_view f) {
  std::string clean;
  clean.reserve(f.size());
  for (const char c : f)
    if (c != '\0') clean += c;
  if (clean.find_first_of(",\"\r\n") == std::string::npos) return clean;
  std::string s = "\"";
  for (const char c : clean) {
    if (c == '"') s += '"';
    s += c;
  }
  return s + '"';
}

std::string csv_line(const std::vector<std::string>& fields) {
  std::string s;
  for (std::size_t i = 0; i < fields.size(); ++i) {
    if (i) s += ',';
    s += csv_field(fields[i]);
  }
  s += '\n';
  return s;
}

std::vector<std::string> split_csv_line(std::string_view line) {
  std::vector<std::string> out(1);
  enum { Start, Plain, Quoted, Closed } st = Start;
  for (std::size_t i = 0; i < line.size(); ++i) {
    const char c = line[i];
    if (st == Quoted) {
      if (c != '"') out.back() += c;
      else if (i + 1 < line.size() && line[i + 1] == '"') out.back() += '"', ++i;
      else st = Closed;
    } else if (c == ',') {
      out.emplace_back();
      st = Start;
    } else if (st == Closed) {
      throw InputError(fmt::format("CSV: text after a closing quote in field {}", out.size()));
    } else if (c == '"' && st == Start) {
      st = Quoted;
    } else {
      out.back() += c;
      st = Plain;
    }
  }
  if (st == Quoted) throw InputError("CSV: unterminated quote");
  return out;
}

std::vector<std::string> csv_records(std::string_view text) {
  std::vector<std::string> out;
  std::size_t start = 0;
  bool quoted = false;
  const auto push = [&](std::size_t end) {
    std::string_view r = text.substr(start, end - start);
    if (!r.empty() && r.back() == '\r') r.remove_suffix(1);
    out.emplace_back(r);
  };
  for (std::size_t i = 0; i < text.size(); ++i) {
    if (text[i] == '"') quoted = !quoted;
    if (text[i] == '\n' && !quoted) {
      push(i);
      start = i + 1;
    }
  }
  if (start < text.size()) push(text.size());
  return out;
}

std::string markdown_cell(std::string_view s) {
  std::string o;
  o.reserve(s.size());
  for (const char c : s) {
    if (c == '|') o += "\\|";
    else if (control(static_cast<unsigned char>(c))) o += ' ';
    else o += c;
  }
  return o;
}

}  // namespace awquad::io
