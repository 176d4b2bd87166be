#pragma once
/// @file Unity-DC-gain linear filters in companion form, discretised exactly (zero-order hold).
///
/// A filter of order n has the characteristic polynomial
///   s^n + c_{n-1} s^{n-1} + ... + c_1 s + c_0,   input gain c_0 (unity DC gain),
/// so its output y obeys y^(n) = c_0 u - sum_j c_j y^(j). The state is (y, y', ..., y^(n-1)).
/// Used for the velocity reference model of [14] (section III-C; paper_notes §4) and for
/// the optional second-order command filter on Phi_d.
#include <Eigen/Core>

#include "awquad/math/assert.hpp"

namespace awquad::control {

inline constexpr int kMaxFilterOrder = 8;

class CompanionFilter {
 public:
  using Vec = Eigen::Matrix<double, Eigen::Dynamic, 1, 0, kMaxFilterOrder, 1>;
  using Mat = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, kMaxFilterOrder,
                            kMaxFilterOrder>;

  CompanionFilter() = default;
  /// coeffs = (c_0, ..., c_{n-1}); dt_s the hold period [s]. Allocation-free afterwards.
  CompanionFilter(const Vec& coeffs, double dt_s);

  /// n-th order reference model a^n / (s + a)^n with all poles at -pole_rad_s.
  static CompanionFilter repeated_pole(int order, double pole_rad_s, double dt_s);
  /// Second order wn^2 / (s^2 + 2 zeta wn s + wn^2).
  static CompanionFilter second_order(double wn_rad_s, double zeta, double dt_s);

  int order() const { return static_cast<int>(c_.size()); }
  /// Sets the output to y0 with all derivatives zero (filter at rest).
  void reset(double y0);
  /// j-th derivative of the output at the current time, 0 <= j <= order; the order-th
  /// derivative depends on the input u held over the coming step.
  /// Inline: the controller reads 12 derivatives per step.
  double derivative(int j, double u) const {
    const int n = order();
    AWQUAD_ASSERT(j >= 0 && j <= n, "derivative order beyond the filter order");
    if (j < n) return x_[j];
    return highest_derivative(u);
  }
  /// y[j] = derivative(j, u) for j = 0 .. N-1, N <= order() + 1: the state read directly
  /// (no per-element checks), with one test for the order-th derivative when N = order() + 1.
  template <int N>
  void derivatives(double u, double (&y)[N]) const {
    static_assert(N >= 1 && N <= kMaxFilterOrder + 1);
    AWQUAD_ASSERT(N <= order() + 1, "derivative order beyond the filter order");
    const double* x = x_.data();
    for (int j = 0; j + 1 < N; ++j) y[j] = x[j];
    y[N - 1] = N - 1 < order() ? x[N - 1] : highest_derivative(u);
  }
  /// Advances one hold period with u held (exact discretisation).
  void advance(double u);

 private:
  /// y^(n) = c_0 u - sum_j c_j y^(j).
  double highest_derivative(double u) const;
  Vec c_, x_, Bd_;
  Mat Ad_;
};

}  // namespace awquad::control
