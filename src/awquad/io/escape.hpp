#pragma once
/// @file One escaping function per output format: every string that comes from a user
/// (scenario, study and case names, descriptions, parameter keys and values) goes through the
/// function of the format it is written into, never raw. Each returns text that the format's
/// reader takes as one literal value, whatever the input bytes (quotes, backslashes, newlines,
/// NUL, control characters, invalid UTF-8, "</script>", a backquote, "system(").
#include <string>
#include <string_view>
#include <vector>

namespace awquad::io {

/// `s` with every invalid UTF-8 sequence (and an overlong or surrogate one) replaced by
/// `replacement`; valid text is returned unchanged.
std::string valid_utf8(std::string_view s, std::string_view replacement = "\xEF\xBF\xBD");

/// A gnuplot single-quoted string literal, quotes included: gnuplot interprets nothing in it
/// (no backquote command, no macro, no backslash escape); ' is written ''; control characters
/// (and DEL) become a space, invalid UTF-8 becomes '?'.
std::string gnuplot_string(std::string_view s);
/// `s` made safe inside a gnuplot comment (`# ...`) of a script or data file: valid UTF-8 text
/// is kept but for control characters and \ ` ' " @ $, which (like invalid bytes) become '_'. (A comment ending in '\'
/// would swallow the next line; nothing else is interpreted, but user text should not steer
/// the script's layout.)
std::string gnuplot_comment(std::string_view s);

/// HTML text or a double- or single-quoted attribute value: & < > " ' as entities, control
/// characters other than tab and newline as a space, invalid UTF-8 as U+FFFD.
std::string html_text(std::string_view s);

/// A JSON string literal, quotes included: " \ and control characters escaped (\n, \t, ...,
/// \u00XX, DEL too), invalid UTF-8 as \ufffd, and '<' as \u003c so that the literal is also
/// safe inside an HTML <script> element (no "</script>", no "<!--").
std::string json_string(std::string_view s);

/// A TOML basic string literal, quotes included: the escapes of json_string but for '<' (kept),
/// so invalid UTF-8 becomes \ufffd (TOML files are UTF-8).
std::string toml_string(std::string_view s);

/// One CSV field (RFC 4180): as is, unless it holds ',', '"', CR or LF; then quoted, with '"'
/// doubled. NUL bytes are dropped.
std::string csv_field(std::string_view s);
/// Joins csv_field()s with ',' and ends the line with '\n'.
std::string csv_line(const std::vector<std::string>& fields);
/// Splits one CSV record (without its line end) into fields, undoing csv_field's quoting.
/// Throws InputError on an unterminated quote or text after a closing quote.
std::vector<std::string> split_csv_line(std::string_view line);
/// Splits a CSV text into records (each without its '\n' or "\r\n"; a quoted newline stays in
/// its field).
std::vector<std::string> csv_records(std::string_view text);

/// A Markdown table cell: '|' as "\|", control characters (newlines too) as a space.
std::string markdown_cell(std::string_view s);

}  // namespace awquad::io
