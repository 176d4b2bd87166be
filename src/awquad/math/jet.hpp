#pragma once
/// @file Second-order forward-mode jets: a value with its first and second time derivatives.
///
/// Used to differentiate the desired attitude (51) and the desired angular velocity (52)
/// exactly, through the same function that computes the value (one equation, one function).
#include <cmath>

namespace awquad {

struct Jet2 {
  double v = 0.0;   ///< value
  double d1 = 0.0;  ///< first time derivative
  double d2 = 0.0;  ///< second time derivative

  constexpr Jet2() = default;
  constexpr Jet2(double value, double first = 0.0, double second = 0.0)  // NOLINT: implicit
      : v(value), d1(first), d2(second) {}
};

inline Jet2 operator+(Jet2 a, Jet2 b) { return {a.v + b.v, a.d1 + b.d1, a.d2 + b.d2}; }
inline Jet2 operator-(Jet2 a, Jet2 b) { return {a.v - b.v, a.d1 - b.d1, a.d2 - b.d2}; }
inline Jet2 operator-(Jet2 a) { return {-a.v, -a.d1, -a.d2}; }
inline Jet2 operator*(Jet2 a, Jet2 b) {
  return {a.v * b.v, a.d1 * b.v + a.v * b.d1, a.d2 * b.v + 2.0 * a.d1 * b.d1 + a.v * b.d2};
}
inline Jet2 operator/(Jet2 a, Jet2 b) {
  // q = a/b; q' = (a' - q b')/b; q'' = (a'' - 2 q' b' - q b'')/b
  const double q = a.v / b.v;
  const double q1 = (a.d1 - q * b.d1) / b.v;
  const double q2 = (a.d2 - 2.0 * q1 * b.d1 - q * b.d2) / b.v;
  return {q, q1, q2};
}
/// Chain rule for a scalar function f with f', f'' evaluated at x.v.
inline Jet2 chain(Jet2 x, double f, double fp, double fpp) {
  return {f, fp * x.d1, fpp * x.d1 * x.d1 + fp * x.d2};
}
/// sin and cos of a jet whose value's sine s and cosine c are known already.
inline Jet2 sin_given(Jet2 x, double s, double c) { return chain(x, s, c, -s); }
inline Jet2 cos_given(Jet2 x, double s, double c) { return chain(x, c, -s, -c); }
inline Jet2 sin(Jet2 x) { return sin_given(x, std::sin(x.v), std::cos(x.v)); }
inline Jet2 cos(Jet2 x) { return cos_given(x, std::sin(x.v), std::cos(x.v)); }
/// atan of a jet whose value's arctangent f = atan(x.v) is known already.
inline Jet2 atan_given(Jet2 x, double f) {
  const double s = 1.0 + x.v * x.v;
  return chain(x, f, 1.0 / s, -2.0 * x.v / (s * s));
}
inline Jet2 atan(Jet2 x) { return atan_given(x, std::atan(x.v)); }

// Overloads for plain doubles so templated laws compile with either scalar.
inline double value_of(double x) { return x; }
inline double value_of(const Jet2& x) { return x.v; }
inline double sin_given(double /*x*/, double s, double /*c*/) { return s; }
inline double cos_given(double /*x*/, double /*s*/, double c) { return c; }
inline double atan_given(double /*x*/, double f) { return f; }

}  // namespace awquad
