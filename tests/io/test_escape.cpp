// io/escape: one escaping function per output format, fed hostile strings; the oracle is each
// format's own reader where we have one (gnuplot itself, toml++, our CSV reader).
#include "awquad/io/escape.hpp"

#include <gtest/gtest.h>
#include <toml++/toml.h>

#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "awquad/plot/process.hpp"
#include "awquad/math/error.hpp"
#include "awquad/math/names.hpp"
#include "awquad/math/user_text.hpp"
#include "support/files.hpp"
#include "support/session.hpp"

namespace fs = std::filesystem;
using namespace awquad;
using namespace awquad::io;
using awquad::plot::find_executable;

namespace {

const std::vector<std::string>& hostile() {
  static const std::vector<std::string> v = {
      "plain",
      "demo\nsystem(\"touch MARKER_NL\")",
      "cr\rsystem('touch MARKER_CR')",
      std::string("nul\0after", 9),
      "back`touch MARKER_BQ`quote",
      "it's \"quoted\"",
      "back\\slash\\",
      "trailing backslash \\",
      "</script><script>alert(1)</script>",
      "<!-- comment",
      "../../etc/passwd",
      "@macro $var #hash",
      "a,b,\"c\"\nd",
      std::string(100000, 'x'),
      "bad utf8 \xff\xfe \xc3\x28 \xed\xa0\x80 \xf0\x9f\x98",
      "good utf8 \xcf\x89 \xe2\x82\xac \xf0\x9f\x98\x80",
      "tab\there\x7f del\x01\x1f",
  };
  return v;
}

bool valid_utf8_bytes(const std::string& s) { return valid_utf8(s) == s; }

}  // namespace

TEST(Escape, Utf8RepairKeepsValidTextAndReplacesEveryBadSequence) {
  EXPECT_EQ(valid_utf8("good \xcf\x89 \xe2\x82\xac"), "good \xcf\x89 \xe2\x82\xac");
  EXPECT_EQ(valid_utf8("\xff", "?"), "?");
  EXPECT_EQ(valid_utf8("\xc0\xaf", "?"), "??");          // overlong '/'
  EXPECT_EQ(valid_utf8("\xed\xa0\x80", "?"), "???");     // a surrogate
  EXPECT_EQ(valid_utf8("\xf0\x9f\x98", "?"), "???");     // truncated
  EXPECT_EQ(valid_utf8("\xf4\x90\x80\x80", "?"), "????");  // above U+10FFFF
}

TEST(Escape, GnuplotStringHasNoControlCharactersAndOnlyDoubledQuotes) {
  for (const auto& s : hostile()) {
    const std::string q = gnuplot_string(s);
    ASSERT_GE(q.size(), 2u);
    EXPECT_EQ(q.front(), '\'');
    EXPECT_EQ(q.back(), '\'');
    const std::string body = q.substr(1, q.size() - 2);
    for (std::size_t i = 0; i < body.size(); ++i) {
      const auto c = static_cast<unsigned char>(body[i]);
      EXPECT_FALSE(c < 0x20 || c == 0x7f) << "control byte in " << q.substr(0, 60);
      if (body[i] == '\'') {  // only as ''
        ASSERT_LT(i + 1, body.size());
        EXPECT_EQ(body[i + 1], '\'');
        ++i;
      }
    }
    EXPECT_TRUE(valid_utf8_bytes(q));
  }
  EXPECT_EQ(gnuplot_string("it's"), "'it''s'");
  EXPECT_EQ(gnuplot_string("a\nb"), "'a b'");
}

TEST(Escape, GnuplotCommentCannotEndALineOrRunAnything) {
  for (const auto& s : hostile()) {
    const std::string c = gnuplot_comment(s);
    EXPECT_EQ(c.find_first_of("\n\r\\`'\"@$", 0), std::string::npos) << c.substr(0, 60);
    EXPECT_EQ(c.find('\0'), std::string::npos);
    EXPECT_TRUE(valid_utf8_bytes(c));
  }
  EXPECT_EQ(gnuplot_comment("case1_no-saturation.2 [rad/s] \xcf\x89"),
            "case1_no-saturation.2 [rad/s] \xcf\x89");
}

// The oracle: gnuplot prints each literal back and runs none of the commands in it.
TEST(Escape, GnuplotItselfReadsEachStringAsOneLiteral) {
  const std::string gnuplot = find_executable("gnuplot");
  if (gnuplot.empty()) GTEST_SKIP() << "gnuplot not installed";
  const fs::path d = test::fresh_temp_path("escape", "gnuplot");
  fs::create_directories(d);
  std::string script = "set print 'printed.txt'\n";
  for (const auto& s : hostile())
    script += "# " + gnuplot_comment(s) + "\nprint " + gnuplot_string(s) + "\n";
  std::ofstream(d / "t.gp") << script;
  const auto r = test::run_in_session({gnuplot, "t.gp"}, 30, {}, d.string());
  EXPECT_EQ(r.status, 0) << r.err;
  EXPECT_FALSE(r.timed_out);
  EXPECT_EQ(r.leftover, 0);
  for (const char* m : {"MARKER_NL", "MARKER_CR", "MARKER_BQ"}) EXPECT_FALSE(fs::exists(d / m)) << m;
  const std::string printed = test::read_text(d / "printed.txt");
  std::string expected;
  for (const auto& s : hostile()) {
    const std::string q = gnuplot_string(s);
    std::string body;
    for (std::size_t i = 1; i + 1 < q.size(); ++i) {
      body += q[i];
      if (q[i] == '\'') ++i;
    }
    expected += body + "\n";
  }
  EXPECT_EQ(printed, expected);
  fs::remove_all(d);
}

TEST(Escape, HtmlTextHasNoMarkupAndNoControlCharacters) {
  for (const auto& s : hostile()) {
    const std::string h = html_text(s);
    EXPECT_EQ(h.find_first_of("<>\"'\r"), std::string::npos) << h.substr(0, 60);
    EXPECT_EQ(h.find('\0'), std::string::npos);
    EXPECT_TRUE(valid_utf8_bytes(h));
  }
  EXPECT_EQ(html_text("a<b>&\"c'"), "a&lt;b&gt;&amp;&quot;c&#39;");
}

TEST(Escape, JsonStringIsValidJsonAndSafeInAScriptElement) {
  for (const auto& s : hostile()) {
    const std::string j = json_string(s);
    EXPECT_EQ(j.find("</"), std::string::npos);
    EXPECT_EQ(j.find("<!--"), std::string::npos);
    for (const char c : j) EXPECT_FALSE(static_cast<unsigned char>(c) < 0x20) << j.substr(0, 60);
    EXPECT_TRUE(valid_utf8_bytes(j));
    // toml++ reads JSON-compatible basic strings: the same escapes (\uXXXX, \n, \", \\).
    const auto t = toml::parse("v = " + j);
    const std::string back = t["v"].value_or(std::string("?"));
    std::string expect = valid_utf8(s);
    EXPECT_EQ(back, expect) << j.substr(0, 60);
  }
  EXPECT_EQ(json_string("a\"b\\c\nd\x01"), "\"a\\\"b\\\\c\\nd\\u0001\"");
}

TEST(Escape, TomlStringRoundTripsThroughTomlpp) {
  for (const auto& s : hostile()) {
    const std::string q = toml_string(s);
    toml::table t;
    ASSERT_NO_THROW(t = toml::parse("v = " + q)) << q.substr(0, 80);
    EXPECT_EQ(t["v"].value_or(std::string("?")), valid_utf8(s));
  }
}

TEST(Escape, CsvQuotesOnlyWhenNeededAndReadsBackEveryField) {
  EXPECT_EQ(csv_line({"case1", "1", "7.5", ""}), "case1,1,7.5,\n");  // unchanged when safe
  EXPECT_EQ(csv_field("a,b"), "\"a,b\"");
  EXPECT_EQ(csv_field("say \"hi\""), "\"say \"\"hi\"\"\"");
  std::vector<std::string> fields;
  for (const auto& s : hostile()) {
    std::string no_nul;
    for (char c : s)
      if (c) no_nul += c;
    fields.push_back(no_nul);
  }
  const std::string text = csv_line(fields) + csv_line({"x", "y"});
  const auto recs = csv_records(text);
  ASSERT_EQ(recs.size(), 2u);
  EXPECT_EQ(split_csv_line(recs[0]), fields);
  EXPECT_EQ(split_csv_line(recs[1]), (std::vector<std::string>{"x", "y"}));
  EXPECT_THROW(split_csv_line("\"open"), InputError);
  EXPECT_THROW(split_csv_line("\"a\"b"), InputError);
}

TEST(Escape, MarkdownCellStaysOneCell) {
  for (const auto& s : hostile()) {
    const std::string m = markdown_cell(s);
    EXPECT_EQ(m.find_first_of("\n\r"), std::string::npos);
    for (std::size_t i = 0; i < m.size(); ++i) {
      if (m[i] == '|') {
        EXPECT_TRUE(i > 0 && m[i - 1] == '\\');
      }
    }
  }
}

TEST(Names, OnlyTheSafeSetIsAName) {
  for (const char* ok : {"case1_no_saturation", "a", "A.b-c_9", "x.y"})
    EXPECT_EQ(name_problem(ok), "") << ok;
  for (const std::string& bad :
       {std::string(), std::string("."), std::string(".."), std::string("../x"), std::string("/abs"),
        std::string("a/b"), std::string(".awquad-staging-999999-0"), std::string("-rf"),
        std::string("a b"), std::string("a\nb"), std::string("notes.txt\nx"), std::string("a,b"),
        std::string("a\"b"), std::string("n\0ul", 4), std::string("\xcf\x89"),
        std::string(kMaxNameLength + 1, 'x'), std::string("summary.json"), std::string("figures"),
        std::string("awquad-manifest.txt")})
    EXPECT_NE(name_problem(bad), "") << user_text(bad);
  EXPECT_EQ(name_problem(std::string(kMaxNameLength, 'x')), "");
  EXPECT_THROW(require_safe_name("cases[0].name", "a\nb"), InputError);
  try {
    require_safe_name("cases[0].name", std::string("a\nb\0c", 5) + std::string(1000, 'y'));
  } catch (const InputError& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("a\\nb\\0c"), std::string::npos) << m;
    EXPECT_LT(m.size(), 400u);
  }
}
