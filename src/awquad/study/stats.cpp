#include "awquad/study/stats.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <random>

#include "awquad/math/assert.hpp"
#include "awquad/math/random.hpp"

namespace awquad::study::stats {

namespace {

/// The continued fraction of I_x(a, b) (modified Lentz), valid for x < (a + 1)/(a + b + 2).
double beta_continued_fraction(double a, double b, double x) {
  constexpr double kTiny = 1e-300, kEps = 1e-16;
  const double qab = a + b, qap = a + 1.0, qam = a - 1.0;
  double c = 1.0, d = 1.0 - qab * x / qap;
  if (std::abs(d) < kTiny) d = kTiny;
  d = 1.0 / d;
  double h = d;
  for (int m = 1; m <= 10000; ++m) {
    const double md = m, m2 = 2.0 * md;
    double aa = md * (b - md) * x / ((qam + m2) * (a + m2));
    d = 1.0 + aa * d;
    if (std::abs(d) < kTiny) d = kTiny;
    c = 1.0 + aa / c;
    if (std::abs(c) < kTiny) c = kTiny;
    d = 1.0 / d;
    h *= d * c;
    aa = -(a + md) * (qab + md) * x / ((a + m2) * (qap + m2));
    d = 1.0 + aa * d;
    if (std::abs(d) < kTiny) d = kTiny;
    c = 1.0 + aa / c;
    if (std::abs(c) < kTiny) c = kTiny;
    d = 1.0 / d;
    const double del = d * c;
    h *= del;
    if (std::abs(del - 1.0) < kEps) break;
  }
  return h;
}

/// The standard normal upper tail P[Z >= z].
double normal_upper(double z) { return 0.5 * std::erfc(z / std::sqrt(2.0)); }

/// Solves f(p) = target for a monotone f on [0, 1] by bisection (increasing: f(lo) < target).
template <class F>
double bisect(F f, double target, bool increasing) {
  double lo = 0.0, hi = 1.0;
  for (int i = 0; i < 200 && hi - lo > 1e-17; ++i) {
    const double mid = 0.5 * (lo + hi);
    if ((f(mid) < target) == increasing)
      lo = mid;
    else
      hi = mid;
  }
  return 0.5 * (lo + hi);
}

}  // namespace

double regularized_beta(double a, double b, double x) {
  AWQUAD_ASSERT(a > 0.0 && b > 0.0 && x >= 0.0 && x <= 1.0,
                "regularized_beta: a, b > 0, x in [0, 1]");
  if (x == 0.0) return 0.0;
  if (x == 1.0) return 1.0;
  const double ln_front =
      std::lgamma(a + b) - std::lgamma(a) - std::lgamma(b) + a * std::log(x) + b * std::log1p(-x);
  const double front = std::exp(ln_front);
  if (x < (a + 1.0) / (a + b + 2.0)) return front * beta_continued_fraction(a, b, x) / a;
  return 1.0 - front * beta_continued_fraction(b, a, 1.0 - x) / b;
}

double binomial_cdf(std::size_t k, std::size_t n, double p) {
  if (k >= n) return 1.0;
  if (p <= 0.0) return 1.0;
  if (p >= 1.0) return 0.0;
  return regularized_beta(static_cast<double>(n - k), static_cast<double>(k) + 1.0, 1.0 - p);
}

Interval clopper_pearson(std::size_t k, std::size_t n, double level) {
  AWQUAD_ASSERT(k <= n && level > 0.0 && level < 1.0, "clopper_pearson: k <= n, 0 < level < 1");
  if (n == 0) return {0.0, 1.0};
  const double tail = 0.5 * (1.0 - level);
  const double nn = static_cast<double>(n);
  Interval r;
  if (k == 0) {
    r.lo = 0.0;
    r.hi = 1.0 - std::pow(tail, 1.0 / nn);
  } else if (k == n) {
    r.lo = std::pow(tail, 1.0 / nn);
    r.hi = 1.0;
  } else {
    // P[X >= k | p] = 1 - cdf(k - 1) grows with p; P[X <= k | p] falls with p.
    r.lo = bisect([&](double p) { return 1.0 - binomial_cdf(k - 1, n, p); }, tail, true);
    r.hi = bisect([&](double p) { return binomial_cdf(k, n, p); }, tail, false);
  }
  return r;
}

Interval paired_difference_exact(std::size_t b, std::size_t c, std::size_t n, double level) {
  AWQUAD_ASSERT(b + c <= n, "paired_difference_exact: b + c <= n");
  if (n == 0) return {-1.0, 1.0};
  const std::size_t m = b + c;
  const Interval D = clopper_pearson(m, n, level);  // the discordance rate delta
  const Interval T = clopper_pearson(b, m, level);  // theta = b/m; [0, 1] when m = 0
  // Delta = delta (2 theta - 1), over the box of the two intervals: each end takes the delta
  // that makes it widest.
  const double f_lo = 2.0 * T.lo - 1.0, f_hi = 2.0 * T.hi - 1.0;
  return {f_lo < 0.0 ? D.hi * f_lo : D.lo * f_lo, f_hi > 0.0 ? D.hi * f_hi : D.lo * f_hi};
}

double mcnemar_exact_p(std::size_t b, std::size_t c) {
  const std::size_t m = b + c;
  if (m == 0) return 1.0;
  const std::size_t k = std::min(b, c);
  const double md = static_cast<double>(m);
  const double lm = std::lgamma(md + 1.0) - md * std::log(2.0);
  double tail = 0.0;
  for (std::size_t i = 0; i <= k; ++i) {
    const double id = static_cast<double>(i);
    tail += std::exp(lm - std::lgamma(id + 1.0) - std::lgamma(md - id + 1.0));
  }
  return std::min(1.0, 2.0 * tail);
}

std::vector<double> holm_adjust(const std::vector<double>& p) {
  const std::size_t m = p.size();
  std::vector<std::size_t> order(m);
  std::iota(order.begin(), order.end(), std::size_t{0});
  std::stable_sort(order.begin(), order.end(),
                   [&](std::size_t i, std::size_t j) { return p[i] < p[j]; });
  std::vector<double> out(m);
  double running = 0.0;
  for (std::size_t r = 0; r < m; ++r) {
    const double adj = std::min(1.0, static_cast<double>(m - r) * p[order[r]]);
    running = std::max(running, adj);
    out[order[r]] = running;
  }
  return out;
}

WilcoxonResult wilcoxon_signed_rank(const std::vector<double>& d) {
  struct Item {
    double abs;
    bool positive;
  };
  std::vector<Item> items;
  for (const double x : d) {
    AWQUAD_ASSERT(std::isfinite(x), "wilcoxon_signed_rank: a non-finite difference");
    if (x != 0.0) items.push_back({std::abs(x), x > 0.0});
  }
  WilcoxonResult r;
  r.n = items.size();
  if (r.n == 0) return r;
  std::sort(items.begin(), items.end(), [](const Item& a, const Item& b) { return a.abs < b.abs; });
  // Doubled midranks (integers): a tie group over ranks i+1 .. j has midrank (i+1+j)/2.
  std::vector<long> rank2(r.n);
  double tie_term = 0.0;  // sum over tie groups of t^3 - t
  for (std::size_t i = 0; i < r.n;) {
    std::size_t j = i;
    while (j < r.n && items[j].abs == items[i].abs) ++j;
    for (std::size_t q = i; q < j; ++q) rank2[q] = static_cast<long>(i + 1 + j);
    const double t = static_cast<double>(j - i);
    tie_term += t * t * t - t;
    i = j;
  }
  long w2 = 0;  // doubled W+
  for (std::size_t i = 0; i < r.n; ++i)
    if (items[i].positive) w2 += rank2[i];
  r.w_plus = 0.5 * static_cast<double>(w2);
  const double nn = static_cast<double>(r.n);
  if (r.n <= kWilcoxonExactMax) {
    // Number of sign patterns per doubled rank sum, scaled by 1/2 per item (probabilities).
    const long total2 = std::accumulate(rank2.begin(), rank2.end(), 0L);
    std::vector<double> dist(static_cast<std::size_t>(total2) + 1, 0.0);
    dist[0] = 1.0;
    long reach = 0;
    for (std::size_t i = 0; i < r.n; ++i) {
      const long rk = rank2[i];
      for (long s = reach; s >= 0; --s) {
        const double v = dist[static_cast<std::size_t>(s)] * 0.5;
        dist[static_cast<std::size_t>(s)] = v;
        dist[static_cast<std::size_t>(s + rk)] += v;
      }
      reach += rk;
    }
    double lower = 0.0, upper = 0.0;
    for (long s = 0; s <= total2; ++s) {
      if (s <= w2) lower += dist[static_cast<std::size_t>(s)];
      if (s >= w2) upper += dist[static_cast<std::size_t>(s)];
    }
    r.p = std::min(1.0, 2.0 * std::min(lower, upper));
    r.exact = true;
  } else {
    const double mean = nn * (nn + 1.0) / 4.0;
    const double var = nn * (nn + 1.0) * (2.0 * nn + 1.0) / 24.0 - tie_term / 48.0;
    const double z =
        var > 0.0 ? std::max(0.0, std::abs(r.w_plus - mean) - 0.5) / std::sqrt(var) : 0.0;
    r.p = std::min(1.0, 2.0 * normal_upper(z));
    r.exact = false;
  }
  return r;
}

std::optional<double> median(std::vector<double> v) {
  if (v.empty()) return std::nullopt;
  std::sort(v.begin(), v.end());
  const std::size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

std::optional<Interval> bootstrap_median_ci(const std::vector<double>& d, std::uint64_t seed,
                                            std::size_t resamples, double level) {
  if (d.empty()) return std::nullopt;
  AWQUAD_ASSERT(resamples > 0 && level > 0.0 && level < 1.0, "bootstrap_median_ci: resamples > 0");
  std::mt19937_64 rng(seed);
  const std::size_t n = d.size();
  std::vector<double> sample(n), medians(resamples);
  for (std::size_t r = 0; r < resamples; ++r) {
    for (std::size_t i = 0; i < n; ++i)
      sample[i] = d[static_cast<std::size_t>(uniform_index(rng, n))];
    medians[r] = *median(sample);
  }
  std::sort(medians.begin(), medians.end());
  const auto quantile = [&](double q) {
    const double pos = std::ceil(q * static_cast<double>(resamples) - 1e-9);
    const std::size_t i =
        static_cast<std::size_t>(std::clamp(pos, 1.0, static_cast<double>(resamples)));
    return medians[i - 1];
  };
  return Interval{quantile(0.5 * (1.0 - level)), quantile(0.5 * (1.0 + level))};
}

}  // namespace awquad::study::stats
