// The accuracy of the controller's Euler-angle trigonometry (docs/performance.md,
// "Trigonometry from R_WB"): EulerTrig(euler_from_rotation(R)) -- libm's sin, cos and tan of
// the rounded angles -- and two ways of reading them off R instead: EulerTrig::of_rotation
// (sin theta and psi's; roll and pitch from libm), and every one of them read off R (the
// quotients below; not used: roll and pitch lose), all measured against the sines
// and cosines of the exact Euler angles of R, evaluated in long double from the identities
// sin(atan2(y, x)) = y / sqrt(x^2 + y^2), cos(asin(s)) = sqrt(1 - s^2).
//
//   build/bench/bench/awquad_trig_accuracy [samples]
//
// Prints, per quantity, the largest and the RMS error in ulps of the value itself and in
// units of 2^-53 (the absolute error for values of order one), over seeded random attitudes:
// the flight envelope (|phi|, |theta| < 1 rad, any psi) and all of them (|theta| < 1.4 rad).
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <random>

#include "awquad/math/rotation.hpp"

namespace {

using L = long double;

struct Stat {
  double max_ulp = 0.0, sum2_ulp = 0.0, max_abs = 0.0, sum2_abs = 0.0;
  long n = 0;
  void add(double x, L ref) {
    const double r = static_cast<double>(ref);
    const L ulp = static_cast<L>(std::nextafter(r, 2.0 * std::abs(r) + 1.0)) - static_cast<L>(r);
    const double e_ulp = static_cast<double>(std::abs(static_cast<L>(x) - ref) / ulp);
    const double e_abs = static_cast<double>(std::abs(static_cast<L>(x) - ref) / 0x1p-53L);
    max_ulp = std::max(max_ulp, e_ulp);
    max_abs = std::max(max_abs, e_abs);
    sum2_ulp += e_ulp * e_ulp;
    sum2_abs += e_abs * e_abs;
    ++n;
  }
  double rms_ulp() const { return std::sqrt(sum2_ulp / static_cast<double>(n)); }
  double rms_abs() const { return std::sqrt(sum2_abs / static_cast<double>(n)); }
};

void measure(const char* title, double roll_pitch_max, long samples) {
  std::mt19937_64 rng(2026);
  std::uniform_real_distribution<double> rp(-roll_pitch_max, roll_pitch_max), yaw(-M_PI, M_PI);
  const char* names[7] = {"sin phi", "cos phi", "sin theta", "cos theta",
                          "tan theta", "sin psi", "cos psi"};
  Stat before[7], after[7], all[7];
  for (long k = 0; k < samples; ++k) {
    const awquad::Vec3 Phi0(rp(rng), rp(rng), yaw(rng));
    const awquad::Mat3 R = awquad::quaternion_from_euler(Phi0).toRotationMatrix();
    const awquad::EulerTrig a(awquad::euler_from_rotation(R));  // the angles
    const awquad::Vec3 Phi = awquad::euler_from_rotation(R);
    const awquad::EulerTrig b = awquad::EulerTrig::of_rotation(R, Phi);
    awquad::EulerTrig q;  // everything off R
    q.sin_theta = std::clamp(-R(2, 0), -1.0, 1.0);
    q.cos_theta = std::sqrt((1.0 - q.sin_theta) * (1.0 + q.sin_theta));
    q.tan_theta = q.sin_theta / q.cos_theta;
    const double h = std::hypot(R(2, 1), R(2, 2));
    q.sin_phi = R(2, 1) / h;
    q.cos_phi = R(2, 2) / h;
    q.sin_psi = b.sin_psi;
    q.cos_psi = b.cos_psi;
    const L s = std::clamp(static_cast<L>(-R(2, 0)), L(-1), L(1));
    const L c = std::sqrt(L(1) - s * s);
    const L h_phi = std::sqrt(static_cast<L>(R(2, 1)) * R(2, 1) + static_cast<L>(R(2, 2)) * R(2, 2));
    const L h_psi = std::sqrt(static_cast<L>(R(1, 0)) * R(1, 0) + static_cast<L>(R(0, 0)) * R(0, 0));
    const L ref[7] = {R(2, 1) / h_phi, R(2, 2) / h_phi, s, c, s / c, R(1, 0) / h_psi, R(0, 0) / h_psi};
    const double va[7] = {a.sin_phi, a.cos_phi, a.sin_theta, a.cos_theta, a.tan_theta, a.sin_psi, a.cos_psi};
    const double vb[7] = {b.sin_phi, b.cos_phi, b.sin_theta, b.cos_theta, b.tan_theta, b.sin_psi, b.cos_psi};
    const double vq[7] = {q.sin_phi, q.cos_phi, q.sin_theta, q.cos_theta, q.tan_theta, q.sin_psi, q.cos_psi};
    for (int i = 0; i < 7; ++i) {
      before[i].add(va[i], ref[i]);
      after[i].add(vb[i], ref[i]);
      all[i].add(vq[i], ref[i]);
    }
  }
  std::printf("\n%s, %ld attitudes\n\n", title, samples);
  std::printf("| quantity | angles: max ulp | RMS ulp | max 2^-53 | of_rotation: max ulp | RMS ulp "
              "| max 2^-53 | all off R: max ulp | RMS ulp | max 2^-53 |\n");
  std::printf("|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|\n");
  for (int i = 0; i < 7; ++i)
    std::printf("| %s | %.3g | %.3f | %.3f | %.3g | %.3f | %.3f | %.3g | %.3f | %.3f |\n", names[i],
                before[i].max_ulp, before[i].rms_ulp(), before[i].max_abs, after[i].max_ulp,
                after[i].rms_ulp(), after[i].max_abs, all[i].max_ulp, all[i].rms_ulp(),
                all[i].max_abs);
}

}  // namespace

int main(int argc, char** argv) {
  const long samples = argc > 1 ? std::atol(argv[1]) : 1000000;
  measure("Flight envelope: |phi|, |theta| < 1 rad", 1.0, samples);
  measure("Steep: |phi|, |theta| < 1.4 rad", 1.4, samples);
  return 0;
}
