#pragma once
/// @file The statistics of the course benchmark (docs/course.md, "The statistics"): exact
/// binomial intervals (Clopper-Pearson), an exact-conservative interval for a paired difference
/// of success rates, Holm's step-down correction, Wilcoxon's signed-rank test and a seeded
/// percentile bootstrap of a median. Pure functions of their arguments (the bootstrap is
/// deterministic for a given seed); no I/O.
#include <cstddef>
#include <cstdint>
#include <optional>
#include <vector>

namespace awquad::study::stats {

struct Interval {
  double lo = 0.0, hi = 0.0;
};

/// The regularized incomplete beta function I_x(a, b) for a, b > 0, x in [0, 1] (continued
/// fraction, Lentz's method; relative accuracy ~1e-14).
double regularized_beta(double a, double b, double x);

/// P[X <= k] for X ~ Binomial(n, p): I_{1-p}(n - k, k + 1) (1 for k >= n).
double binomial_cdf(std::size_t k, std::size_t n, double p);

/// Clopper-Pearson's exact interval for a binomial proportion k/n at confidence `level`
/// (0 < level < 1): lo solves P[X >= k | lo] = (1-level)/2 (0 at k = 0), hi solves
/// P[X <= k | hi] = (1-level)/2 (1 at k = n). Closed forms: k = 0 gives hi = 1 -
/// ((1-level)/2)^(1/n), k = n gives lo = ((1-level)/2)^(1/n). n = 0 gives [0, 1] (nothing is
/// known).
Interval clopper_pearson(std::size_t k, std::size_t n, double level = 0.95);

/// An interval for the paired difference of success rates Delta = (b - c)/n on n paired items,
/// b of them won by A alone and c by B alone, from exact binomial intervals only. With the
/// discordance rate delta = (b + c)/n and the share theta = b/(b + c) of the discordant items
/// won by A, Delta = delta (2 theta - 1); the interval is the range of that product over the
/// Clopper-Pearson intervals (at `level`) of delta and theta. Its sign is that of McNemar's
/// exact test (it excludes 0 exactly when theta's interval excludes 1/2, i.e. when
/// mcnemar_exact_p < 1 - level), and with no discordant item it is +- the exact bound on the
/// discordance rate, 1 - ((1-level)/2)^(1/n) (1.83 % for n = 200), never a point.
Interval paired_difference_exact(std::size_t b, std::size_t c, std::size_t n, double level = 0.95);

/// McNemar's exact test: the two-sided p-value of b successes out of b + c discordant pairs
/// under Binomial(b + c, 1/2): min(1, 2 P[X <= min(b, c)]); 1 when b + c = 0.
double mcnemar_exact_p(std::size_t b, std::size_t c);

/// Holm's step-down adjustment (Holm 1979) of m p-values: with p_(1) <= ... <= p_(m),
/// adjusted p_(i) = max_{j <= i} min(1, (m - j + 1) p_(j)); returned in the input order. Rejecting
/// where the adjusted p < alpha controls the family-wise error rate at alpha.
std::vector<double> holm_adjust(const std::vector<double>& p);

struct WilcoxonResult {
  std::size_t n = 0;    ///< pairs with a non-zero difference (zeros are dropped)
  double w_plus = 0.0;  ///< sum of the (mid)ranks of the positive differences
  double p = 1.0;       ///< two-sided p-value (1 when n = 0)
  bool exact = true;    ///< exact distribution (n <= kWilcoxonExactMax), else normal
};

/// Up to this many non-zero differences the signed-rank distribution is enumerated exactly.
inline constexpr std::size_t kWilcoxonExactMax = 300;

/// Wilcoxon's signed-rank test of "the differences d are symmetric about 0": zeros dropped,
/// |d| ranked with midranks for ties, W+ the rank sum of the positive ones. For n <=
/// kWilcoxonExactMax the two-sided p-value is exact under the null given the ranks (every sign
/// pattern equally likely; computed over doubled ranks, so midranks are exact):
/// p = min(1, 2 min(P[W+ <= w], P[W+ >= w])). Above, the normal approximation with the tie
/// correction and a continuity correction of 1/2.
WilcoxonResult wilcoxon_signed_rank(const std::vector<double>& d);

/// Median of the values (the mean of the two middle ones for an even count); nullopt if none.
std::optional<double> median(std::vector<double> v);

/// The percentile bootstrap interval of the median of d at confidence `level`: `resamples`
/// resamples of size n drawn with replacement by std::mt19937_64 seeded with `seed` (indices
/// by math/random.hpp's uniform_index, the same on every platform); the (1-level)/2 and
/// (1+level)/2 empirical quantiles (type 1: the ceil(q R)-th smallest) of the resampled
/// medians. nullopt when d is empty.
std::optional<Interval> bootstrap_median_ci(const std::vector<double>& d, std::uint64_t seed,
                                            std::size_t resamples = 2000, double level = 0.95);

}  // namespace awquad::study::stats
