#include "awquad/study/param.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <limits>
#include <random>
#include <toml++/toml.h>

#include "awquad/math/error.hpp"
#include "awquad/math/user_text.hpp"

namespace awquad::study {

namespace {

constexpr const char* kForms =
    "expected KEY=START:STEP:STOP, KEY={V1,V2,...} or KEY=uniform(A,B)";
constexpr std::size_t kMaxSamples = 1'000'000'000;

std::string trim(std::string_view s) {
  const auto b = s.find_first_not_of(" \t");
  if (b == std::string_view::npos) return {};
  const auto e = s.find_last_not_of(" \t");
  return std::string(s.substr(b, e - b + 1));
}

[[noreturn]] void bad(const std::string& text, const std::string& what) {
  throw InputError(fmt::format("--param \"{}\": {}", user_text(text), what));
}

bool parse_double(const std::string& s, double& out) {
  if (s.empty()) return false;
  const char* b = s.data();
  const char* e = s.data() + s.size();
  if (*b == '+') ++b;
  const auto r = std::from_chars(b, e, out);
  return r.ec == std::errc() && r.ptr == e && std::isfinite(out);
}

bool is_integer_literal(const std::string& s) {
  std::size_t i = (!s.empty() && (s[0] == '-' || s[0] == '+')) ? 1 : 0;
  if (i == s.size()) return false;
  return std::all_of(s.begin() + static_cast<std::ptrdiff_t>(i), s.end(),
                     [](char c) { return c >= '0' && c <= '9'; });
}

/// Decimals written in a plain decimal literal ("0.25" -> 2, "3" -> 0); -1 with an exponent.
int decimals_of(const std::string& s) {
  if (s.find_first_of("eE") != std::string::npos) return -1;
  const auto dot = s.find('.');
  return dot == std::string::npos ? 0 : static_cast<int>(s.size() - dot - 1);
}

double number_or_fail(const std::string& text, const std::string& what, const std::string& s) {
  double v = 0.0;
  if (!parse_double(s, v)) bad(text, fmt::format("{} \"{}\" is not a finite number", what, s));
  return v;
}

/// Splits at top-level commas (outside brackets, braces and quotes).
std::vector<std::string> split_top_level(std::string_view s) {
  std::vector<std::string> parts;
  int depth = 0;
  char quote = 0;
  std::size_t start = 0;
  for (std::size_t i = 0; i < s.size(); ++i) {
    const char c = s[i];
    if (quote) {
      if (c == '\\' && quote == '"') ++i;
      else if (c == quote) quote = 0;
    } else if (c == '"' || c == '\'') {
      quote = c;
    } else if (c == '[' || c == '{') {
      ++depth;
    } else if (c == ']' || c == '}') {
      --depth;
    } else if (c == ',' && depth == 0) {
      parts.push_back(trim(s.substr(start, i - start)));
      start = i + 1;
    }
  }
  parts.push_back(trim(s.substr(start)));
  return parts;
}

Value list_value(const std::string& text, const std::string& item) {
  toml::table t;
  try {
    t = toml::parse("v = " + item, std::string_view("--param"));
  } catch (const toml::parse_error&) {
    const bool bare = !item.empty() && std::all_of(item.begin(), item.end(), [](char ch) {
      return std::isalnum(static_cast<unsigned char>(ch)) || ch == '_' || ch == '-';
    });
    if (!bare) bad(text, fmt::format("list value \"{}\" is not a TOML value or a bare word", item));
    return Value(item);
  }
  const toml::node* n = t.get("v");
  if (auto f = n->as_floating_point()) {
    if (!std::isfinite(f->get())) bad(text, fmt::format("list value \"{}\" is not finite", item));
    return Value(f->get());
  }
  if (auto i = n->as_integer()) return Value(static_cast<std::int64_t>(i->get()));
  if (auto b = n->as_boolean()) return Value(b->get());
  if (auto s = n->as_string()) return Value(std::string(s->get()));
  bad(text, fmt::format("list value \"{}\": expected a number, a boolean or a string", item));
}

void parse_range(ParamSpec& p, const std::string& spec) {
  const auto c1 = spec.find(':');
  const auto c2 = spec.find(':', c1 + 1);
  if (c2 == std::string::npos || spec.find(':', c2 + 1) != std::string::npos)
    bad(p.text, fmt::format("range \"{}\" is malformed; {}", spec, kForms));
  const std::string s0 = trim(spec.substr(0, c1)), s1 = trim(spec.substr(c1 + 1, c2 - c1 - 1)),
                    s2 = trim(spec.substr(c2 + 1));
  const double start = number_or_fail(p.text, "START", s0);
  const double step = number_or_fail(p.text, "STEP", s1);
  const double stop = number_or_fail(p.text, "STOP", s2);
  if (step == 0.0) bad(p.text, "STEP is 0; expected a non-zero step");
  if (step > 0.0 && start > stop)
    bad(p.text, fmt::format("START {} > STOP {} with a positive STEP; expected START <= STOP",
                            s0, s2));
  if (step < 0.0 && start < stop)
    bad(p.text, fmt::format("START {} < STOP {} with a negative STEP; expected START >= STOP",
                            s0, s2));
  // >= 0; STOP - START can overflow (-1e308:1e308:1e308 has 3 values), then the quotients do not.
  const double span =
      std::isfinite(stop - start) ? (stop - start) / step : stop / step - start / step;
  if (!(span < static_cast<double>(kMaxValuesPerParam)))
    bad(p.text, fmt::format("the range has more than {} values", kMaxValuesPerParam));
  const auto n = static_cast<std::size_t>(std::floor(span + 1e-9)) + 1;
  if (is_integer_literal(s0) && is_integer_literal(s1) && is_integer_literal(s2)) {
    const auto a = static_cast<std::int64_t>(start), d = static_cast<std::int64_t>(step);
    for (std::size_t i = 0; i < n; ++i) p.values.emplace_back(a + static_cast<std::int64_t>(i) * d);
    return;
  }
  const int dec0 = decimals_of(s0), dec1 = decimals_of(s1);
  const int dec = (dec0 < 0 || dec1 < 0) ? -1 : std::max(dec0, dec1);
  for (std::size_t i = 0; i < n; ++i) {
    double v = start + static_cast<double>(i) * step;
    if (!std::isfinite(v))  // i * STEP overflowed although the value itself is within [START, STOP]
      v = static_cast<double>(static_cast<long double>(start) +
                              static_cast<long double>(i) * static_cast<long double>(step));
    if (dec >= 0) {
      // Round to the decimals written, so 0:0.1:0.3 gives 0.3, not 0.30000000000000004.
      const std::string r = fmt::format("{:.{}f}", v, dec);
      parse_double(r, v);
    }
    if (v == 0.0) v = 0.0;  // no -0
    p.values.emplace_back(v);
  }
}

void parse_uniform(ParamSpec& p, const std::string& spec) {
  if (spec.back() != ')') bad(p.text, fmt::format("\"{}\" is malformed; expected uniform(A,B)", spec));
  const auto args = split_top_level(std::string_view(spec).substr(8, spec.size() - 9));
  if (args.size() != 2) bad(p.text, "expected uniform(A,B) with two numbers");
  p.lo = number_or_fail(p.text, "A", args[0]);
  p.hi = number_or_fail(p.text, "B", args[1]);
  if (!(p.lo < p.hi)) bad(p.text, fmt::format("uniform({},{}): expected A < B", args[0], args[1]));
}

}  // namespace

std::string toml_literal(const Value& v) {
  if (const double* d = std::get_if<double>(&v)) {
    std::string s = fmt::format("{}", *d);
    if (s.find_first_of(".eEn") == std::string::npos) s += ".0";  // "n": inf/nan never occur
    return s;
  }
  if (const auto* i = std::get_if<std::int64_t>(&v)) return fmt::format("{}", *i);
  if (const bool* b = std::get_if<bool>(&v)) return *b ? "true" : "false";
  std::string out = "\"";
  for (const char c : std::get<std::string>(v)) {
    if (c == '"' || c == '\\') out += '\\';
    out += c;
  }
  return out + "\"";
}

std::string value_text(const Value& v) {
  if (const double* d = std::get_if<double>(&v)) return fmt::format("{}", *d);
  if (const auto* i = std::get_if<std::int64_t>(&v)) return fmt::format("{}", *i);
  if (const bool* b = std::get_if<bool>(&v)) return *b ? "true" : "false";
  return std::get<std::string>(v);
}

ParamSpec parse_param(const std::string& text) {
  ParamSpec p;
  p.text = text;
  const auto eq = text.find('=');
  if (eq == std::string::npos) bad(text, std::string("no '='; ") + kForms);
  p.key = trim(text.substr(0, eq));
  const std::string spec = trim(text.substr(eq + 1));
  if (p.key.empty()) bad(text, std::string("the key is empty; ") + kForms);
  if (spec.empty()) bad(text, std::string("the value is empty; ") + kForms);
  try {
    parse_key_path(p.key);
  } catch (const InputError& e) {
    bad(text, e.what());
  }
  if (spec.front() == '{') {
    p.kind = ParamSpec::Kind::List;
    if (spec.back() != '}') bad(text, "the list is not closed by '}'");
    const std::string inner = trim(std::string_view(spec).substr(1, spec.size() - 2));
    if (inner.empty()) bad(text, "the list is empty");
    for (const std::string& item : split_top_level(inner)) {
      if (item.empty()) bad(text, "the list has an empty element");
      p.values.push_back(list_value(text, item));
    }
  } else if (spec.rfind("uniform(", 0) == 0) {
    p.kind = ParamSpec::Kind::Uniform;
    parse_uniform(p, spec);
  } else if (spec.find(':') != std::string::npos) {
    p.kind = ParamSpec::Kind::Range;
    parse_range(p, spec);
  } else {
    bad(text, fmt::format("\"{}\" is not a range, a list or uniform(A,B) (use --set for a single "
                          "value); {}",
                          spec, kForms));
  }
  return p;
}

double unit_interval(std::uint64_t bits) {
  return static_cast<double>(bits >> 11) * 0x1.0p-53;
}

SamplePlan SamplePlan::grid(const std::vector<ParamSpec>& params) {
  SamplePlan s;
  s.params_ = params;
  s.count_ = 1;
  for (const ParamSpec& p : params) {
    if (p.kind == ParamSpec::Kind::Uniform)
      throw InputError(fmt::format("--param \"{}\": uniform(A,B) needs --random N (a random sweep)",
                                   p.text));
    if (s.count_ > kMaxSamples / p.values.size())
      throw InputError(fmt::format("the grid has more than {} samples", kMaxSamples));
    s.count_ *= p.values.size();
  }
  return s;
}

SamplePlan SamplePlan::random(const std::vector<ParamSpec>& params, std::uint64_t n,
                              std::uint64_t seed) {
  if (n == 0) throw InputError("--random N: expected N >= 1");
  if (n > 100'000'000) throw InputError("--random N: expected N <= 100000000");
  if (params.empty())
    throw InputError("--random N needs at least one --param KEY=uniform(A,B)");
  for (const ParamSpec& p : params)
    if (p.kind != ParamSpec::Kind::Uniform)
      throw InputError(fmt::format(
          "--param \"{}\": a random sweep (--random) takes only KEY=uniform(A,B) parameters", p.text));
  SamplePlan s;
  s.params_ = params;
  s.random_ = true;
  s.count_ = static_cast<std::size_t>(n);
  s.draws_.resize(s.count_ * params.size());
  std::mt19937_64 gen(seed);  // its output sequence is fixed by the C++ standard
  for (std::size_t i = 0; i < s.count_; ++i)
    for (std::size_t j = 0; j < params.size(); ++j) {
      const ParamSpec& p = params[j];
      double v = p.lo + (p.hi - p.lo) * unit_interval(gen());
      if (!(v < p.hi)) v = std::nextafter(p.hi, p.lo);  // rounding can reach hi
      s.draws_[i * params.size() + j] = v;
    }
  return s;
}

std::vector<Value> SamplePlan::values(std::size_t i) const {
  std::vector<Value> out(params_.size());
  if (random_) {
    for (std::size_t j = 0; j < params_.size(); ++j) out[j] = draws_[i * params_.size() + j];
    return out;
  }
  std::size_t rest = i;
  for (std::size_t j = params_.size(); j-- > 0;) {
    const std::size_t n = params_[j].values.size();
    out[j] = params_[j].values[rest % n];
    rest /= n;
  }
  return out;
}

}  // namespace awquad::study
