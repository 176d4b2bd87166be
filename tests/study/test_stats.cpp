// The statistics of the course benchmark (study/stats.hpp) against closed forms, exact
// enumerations and published values (R's binom.test, wilcox.test and p.adjust examples).
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "awquad/study/stats.hpp"

using namespace awquad::study::stats;

TEST(Stats, RegularizedBetaClosedForms) {
  for (const double x : {0.0, 0.1, 0.37, 0.5, 0.9, 1.0}) {
    EXPECT_NEAR(regularized_beta(1.0, 1.0, x), x, 1e-14);
    EXPECT_NEAR(regularized_beta(3.0, 1.0, x), x * x * x, 1e-14);  // x^a
    EXPECT_NEAR(regularized_beta(1.0, 4.0, x), 1.0 - std::pow(1.0 - x, 4.0), 1e-14);
  }
  for (const double a : {0.5, 2.0, 17.0, 250.0})
    EXPECT_NEAR(regularized_beta(a, a, 0.5), 0.5, 1e-13);
}

TEST(Stats, BinomialCdfEqualsTheDirectSum) {
  for (const std::size_t n : {1u, 5u, 20u, 60u})
    for (const double p : {0.03, 0.5, 0.81})
      for (std::size_t k = 0; k <= n; ++k) {
        const double nd = static_cast<double>(n);
        double sum = 0.0;
        for (std::size_t i = 0; i <= k; ++i) {
          const double id = static_cast<double>(i);
          sum +=
              std::exp(std::lgamma(nd + 1.0) - std::lgamma(id + 1.0) - std::lgamma(nd - id + 1.0) +
                       id * std::log(p) + (nd - id) * std::log1p(-p));
        }
        EXPECT_NEAR(binomial_cdf(k, n, p), std::min(1.0, sum), 1e-12)
            << k << "/" << n << " p " << p;
      }
}

TEST(Stats, ClopperPearsonClosedFormsAndPublishedValues) {
  // k = 0 and k = n: the closed forms; 0 of 200 gives the exact 1.83 % bound.
  for (const std::size_t n : {1u, 10u, 200u}) {
    const double nd = static_cast<double>(n);
    const Interval z = clopper_pearson(0, n);
    EXPECT_EQ(z.lo, 0.0);
    EXPECT_NEAR(z.hi, 1.0 - std::pow(0.025, 1.0 / nd), 1e-15);
    const Interval f = clopper_pearson(n, n);
    EXPECT_NEAR(f.lo, std::pow(0.025, 1.0 / nd), 1e-15);
    EXPECT_EQ(f.hi, 1.0);
  }
  EXPECT_NEAR(clopper_pearson(0, 200).hi, 0.018275, 1e-6);
  // R: binom.test(5, 20)$conf.int = 0.08657147 0.49104587; binom.test(7, 10): 0.3475471 0.9332605.
  const Interval a = clopper_pearson(5, 20);
  EXPECT_NEAR(a.lo, 0.08657147, 1e-8);
  EXPECT_NEAR(a.hi, 0.49104587, 1e-8);
  const Interval b = clopper_pearson(7, 10);
  EXPECT_NEAR(b.lo, 0.3475471, 1e-7);
  EXPECT_NEAR(b.hi, 0.9332605, 1e-7);
  // The defining tail equations hold at the bounds.
  const Interval c = clopper_pearson(37, 150);
  EXPECT_NEAR(1.0 - binomial_cdf(36, 150, c.lo), 0.025, 1e-12);
  EXPECT_NEAR(binomial_cdf(37, 150, c.hi), 0.025, 1e-12);
  const Interval none = clopper_pearson(0, 0);
  EXPECT_EQ(none.lo, 0.0);
  EXPECT_EQ(none.hi, 1.0);
}

TEST(Stats, PairedDifferenceExactNeverCollapsesAndAgreesWithMcNemar) {
  // No discordant pair of 200: +- the exact bound on the discordance rate, not a point.
  const Interval z = paired_difference_exact(0, 0, 200);
  const double bound = 1.0 - std::pow(0.025, 1.0 / 200.0);  // 1.83 %
  EXPECT_NEAR(z.hi, bound, 1e-15);
  EXPECT_NEAR(z.lo, -bound, 1e-15);
  // Symmetric in the roles of A and B, and it contains the estimate (b - c)/n.
  const Interval p = paired_difference_exact(12, 3, 200), q = paired_difference_exact(3, 12, 200);
  EXPECT_NEAR(p.lo, -q.hi, 1e-15);
  EXPECT_NEAR(p.hi, -q.lo, 1e-15);
  EXPECT_LT(p.lo, 9.0 / 200.0);
  EXPECT_GT(p.hi, 9.0 / 200.0);
  // The range of delta (2 theta - 1) over the two Clopper-Pearson intervals.
  const Interval D = clopper_pearson(15, 200), T = clopper_pearson(12, 15);
  EXPECT_EQ(p.lo, D.lo * (2.0 * T.lo - 1.0));
  EXPECT_EQ(p.hi, D.hi * (2.0 * T.hi - 1.0));
  // It excludes 0 exactly when McNemar's exact p-value is below 5 %.
  for (std::size_t b = 0; b <= 25; ++b)
    for (std::size_t c = 0; c <= 25; ++c) {
      const Interval d = paired_difference_exact(b, c, 100);
      const bool excludes = d.lo > 0.0 || d.hi < 0.0;
      EXPECT_EQ(excludes, mcnemar_exact_p(b, c) < 0.05) << b << " vs " << c;
      EXPECT_LE(d.lo, (static_cast<double>(b) - static_cast<double>(c)) / 100.0);
      EXPECT_GE(d.hi, (static_cast<double>(b) - static_cast<double>(c)) / 100.0);
    }
}

TEST(Stats, McNemarExactEqualsTheBinomialSum) {
  EXPECT_EQ(mcnemar_exact_p(0, 0), 1.0);
  EXPECT_NEAR(mcnemar_exact_p(0, 5), 2.0 / 32.0, 1e-15);
  EXPECT_NEAR(mcnemar_exact_p(1, 9), 2.0 * 11.0 / 1024.0, 1e-15);
  EXPECT_EQ(mcnemar_exact_p(4, 4), 1.0);
}

TEST(Stats, HolmMatchesTheTextbookExample) {
  // R: p.adjust(c(0.01, 0.04, 0.03, 0.005), "holm") = 0.03 0.06 0.06 0.02.
  const std::vector<double> adj = holm_adjust({0.01, 0.04, 0.03, 0.005});
  ASSERT_EQ(adj.size(), 4u);
  EXPECT_NEAR(adj[0], 0.03, 1e-15);
  EXPECT_NEAR(adj[1], 0.06, 1e-15);
  EXPECT_NEAR(adj[2], 0.06, 1e-15);
  EXPECT_NEAR(adj[3], 0.02, 1e-15);
  EXPECT_EQ(holm_adjust({0.7, 0.9})[1], 1.0);  // capped at 1
  EXPECT_TRUE(holm_adjust({}).empty());
}

TEST(Stats, WilcoxonExactSmallSampleTables) {
  // All five positive: P = 2 / 2^5.
  const WilcoxonResult a = wilcoxon_signed_rank({0.3, 1.0, 2.0, 4.0, 5.0});
  EXPECT_EQ(a.n, 5u);
  EXPECT_EQ(a.w_plus, 15.0);
  EXPECT_NEAR(a.p, 0.0625, 1e-15);
  EXPECT_TRUE(a.exact);
  // n = 10, W+ = 8: P[W+ <= 8] = 25 / 1024 (the table's critical value at 0.05, two-sided).
  std::vector<double> d;
  for (int i = 1; i <= 10; ++i) d.push_back(i == 8 ? 8.0 : -static_cast<double>(i));
  const WilcoxonResult b = wilcoxon_signed_rank(d);
  EXPECT_EQ(b.w_plus, 8.0);
  EXPECT_NEAR(b.p, 50.0 / 1024.0, 1e-15);
  // R's example (Hollander & Wolfe, depression scores): V = 40, p-value = 0.03906.
  const std::vector<double> x = {1.83, 0.50, 1.62, 2.48, 1.68, 1.88, 1.55, 3.06, 1.30};
  const std::vector<double> y = {0.878, 0.647, 0.598, 2.05, 1.06, 1.29, 1.06, 3.14, 1.29};
  std::vector<double> xy;
  for (std::size_t i = 0; i < x.size(); ++i) xy.push_back(x[i] - y[i]);
  const WilcoxonResult c = wilcoxon_signed_rank(xy);
  EXPECT_EQ(c.w_plus, 40.0);
  EXPECT_NEAR(c.p, 20.0 / 512.0, 1e-15);
  // Zeros are dropped; ties take midranks (exact over doubled ranks): {1, 1, -1} has ranks 2, 2, 2,
  // W+ = 4 and P[W+ >= 4] = P[W+ <= 2] = 4/8.
  const WilcoxonResult t = wilcoxon_signed_rank({0.0, 1.0, 1.0, -1.0, 0.0});
  EXPECT_EQ(t.n, 3u);
  EXPECT_EQ(t.w_plus, 4.0);
  EXPECT_NEAR(t.p, 1.0, 1e-15);
  EXPECT_EQ(wilcoxon_signed_rank({0.0, 0.0}).p, 1.0);
}

TEST(Stats, WilcoxonNormalApproximationAboveTheExactLimit) {
  // n = 400 alternating signs of equal magnitude pairs: W+ at its mean, p = 1; all positive: tiny.
  std::vector<double> sym, pos;
  for (int i = 1; i <= 200; ++i) {
    sym.push_back(i);
    sym.push_back(-i);
  }
  for (int i = 1; i <= 400; ++i) pos.push_back(i);
  const WilcoxonResult s = wilcoxon_signed_rank(sym);
  EXPECT_FALSE(s.exact);
  EXPECT_NEAR(s.p, 1.0, 1e-12);
  const WilcoxonResult p = wilcoxon_signed_rank(pos);
  EXPECT_FALSE(p.exact);
  const double n = 400.0, mean = n * (n + 1) / 4, sd = std::sqrt(n * (n + 1) * (2 * n + 1) / 24);
  const double want = std::erfc((n * (n + 1) / 2 - mean - 0.5) / sd / std::sqrt(2.0));
  EXPECT_GT(want, 0.0);
  EXPECT_NEAR(p.p / want, 1.0, 1e-9);
  // At the limit the exact and the normal p-values agree to a per cent (here p = 0.0354).
  std::vector<double> e;
  for (std::size_t i = 1; i <= kWilcoxonExactMax; ++i) {
    const double x = static_cast<double>(i);
    e.push_back(i % 7 == 0 || i % 2 == 0 ? -x : x);
  }
  const WilcoxonResult ex = wilcoxon_signed_rank(e);
  e.push_back(-0.5);  // one more, smallest, negative: the normal branch
  const WilcoxonResult nx = wilcoxon_signed_rank(e);
  EXPECT_TRUE(ex.exact);
  EXPECT_FALSE(nx.exact);
  EXPECT_NEAR(ex.p, 0.035386, 1e-5);
  EXPECT_NEAR(nx.p / ex.p, 1.0, 0.02);
}

TEST(Stats, BootstrapMedianIsSeededAndExactOnSmallCases) {
  EXPECT_FALSE(bootstrap_median_ci({}, 1).has_value());
  const auto one = bootstrap_median_ci({2.5}, 7);
  ASSERT_TRUE(one);
  EXPECT_EQ(one->lo, 2.5);
  EXPECT_EQ(one->hi, 2.5);
  // {0, 1}: resampled medians 0, 0.5, 1 with probabilities 1/4, 1/2, 1/4: [0, 1].
  const auto two = bootstrap_median_ci({0.0, 1.0}, 3);
  EXPECT_EQ(two->lo, 0.0);
  EXPECT_EQ(two->hi, 1.0);
  std::vector<double> d;
  for (int i = 0; i < 101; ++i) d.push_back(std::sin(0.37 * i) + 0.01 * i);
  const auto a = bootstrap_median_ci(d, 11), b = bootstrap_median_ci(d, 11);
  EXPECT_EQ(a->lo, b->lo);  // the same seed, the same interval
  EXPECT_EQ(a->hi, b->hi);
  const double m = *median(d);
  EXPECT_LT(a->lo, m);
  EXPECT_GT(a->hi, m);
}
