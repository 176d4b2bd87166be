#include "awquad/control/linear_filter.hpp"

#include <unsupported/Eigen/MatrixFunctions>

#include "awquad/math/assert.hpp"
#include "awquad/math/small_products.hpp"

namespace awquad::control {

CompanionFilter::CompanionFilter(const Vec& coeffs, double dt_s) : c_(coeffs) {
  const int n = static_cast<int>(coeffs.size());
  AWQUAD_ASSERT(n >= 1 && n <= kMaxFilterOrder, "filter order out of range");
  AWQUAD_ASSERT(dt_s > 0.0, "filter hold period must be positive");
  // Augmented matrix exponential: expm([[A, B], [0, 0]] dt) = [[Ad, Bd], [0, 1]].
  Eigen::MatrixXd aug = Eigen::MatrixXd::Zero(n + 1, n + 1);
  for (int i = 0; i + 1 < n; ++i) aug(i, i + 1) = 1.0;
  for (int j = 0; j < n; ++j) aug(n - 1, j) = -coeffs[j];
  aug(n - 1, n) = coeffs[0];
  const Eigen::MatrixXd E = (aug * dt_s).exp();
  Ad_ = E.topLeftCorner(n, n);
  Bd_ = E.topRightCorner(n, 1);
  x_ = Vec::Zero(n);
}

CompanionFilter CompanionFilter::repeated_pole(int order, double a, double dt_s) {
  AWQUAD_ASSERT(order >= 1 && order <= kMaxFilterOrder, "filter order out of range");
  // (s + a)^n = sum_j C(n, j) a^(n-j) s^j
  Vec c(order);
  double binom = 1.0;  // C(n, j)
  for (int j = 0; j < order; ++j) {
    c[j] = binom * std::pow(a, order - j);
    binom = binom * (order - j) / (j + 1);
  }
  return CompanionFilter(c, dt_s);
}

CompanionFilter CompanionFilter::second_order(double wn, double zeta, double dt_s) {
  Vec c(2);
  c << wn * wn, 2.0 * zeta * wn;
  return CompanionFilter(c, dt_s);
}

void CompanionFilter::reset(double y0) {
  x_.setZero();
  x_[0] = y0;
}

double CompanionFilter::highest_derivative(double u) const { return c_[0] * u - c_.dot(x_); }

namespace {
// x <- Ad x + Bd u for a compile-time order N (unrolled; the same summation order as Eigen's
// matrix-vector kernel: sum over j in order, then + Bd u, so results are bit-identical).
//
// Two rows at a time in a Double2 (small_products.hpp): each lane does the operations of its
// row in the same order, so the bits are those of the scalar loop; an odd last row is done
// alone.

template <int N>
void advance_fixed(const double* A, const double* B, double* x, double u) {
  double next[N];
  int i = 0;
#pragma GCC unroll 4
  for (; i + 1 < N; i += 2) {
    Double2 s = {0.0, 0.0};
#pragma GCC unroll 8
    for (int j = 0; j < N; ++j) {
      Double2 a;
      __builtin_memcpy(&a, &A[i + j * N], sizeof a);  // rows i, i+1 of column j (column-major Ad)
      s += a * x[j];
    }
    Double2 b;
    __builtin_memcpy(&b, &B[i], sizeof b);
    s += b * u;
    next[i] = s[0];
    next[i + 1] = s[1];
  }
  for (; i < N; ++i) {
    double s = 0.0;
#pragma GCC unroll 8
    for (int j = 0; j < N; ++j) s += A[i + j * N] * x[j];
    next[i] = s + B[i] * u;
  }
#pragma GCC unroll 8
  for (int k = 0; k < N; ++k) x[k] = next[k];
}
}  // namespace

void CompanionFilter::advance(double u) {
  // Eigen's dynamic-size product (max 8) goes through its general matrix-vector kernel:
  // ~290 instructions per call at n = 4 against ~40 here (callgrind).
  const double* A = Ad_.data();
  const double* B = Bd_.data();
  double* x = x_.data();
  switch (order()) {
    case 1: advance_fixed<1>(A, B, x, u); break;
    case 2: advance_fixed<2>(A, B, x, u); break;
    case 3: advance_fixed<3>(A, B, x, u); break;
    case 4: advance_fixed<4>(A, B, x, u); break;
    case 5: advance_fixed<5>(A, B, x, u); break;
    case 6: advance_fixed<6>(A, B, x, u); break;
    case 7: advance_fixed<7>(A, B, x, u); break;
    default: advance_fixed<8>(A, B, x, u); break;
  }
}

}  // namespace awquad::control
