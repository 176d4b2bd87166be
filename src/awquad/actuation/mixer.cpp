#include "awquad/actuation/mixer.hpp"

#include <cmath>

#include "awquad/math/assert.hpp"
#include "awquad/math/small_products.hpp"

namespace awquad::actuation {

Mixer::Mixer(const model::VehicleParams& vp)
    : n_(vp.rotor_count()),
      B_(MixMat::Zero()),
      B_inv_(MixInvMat::Zero()),
      M_(Mat4::Zero()),
      M_inv_(Mat4::Zero()) {
  AWQUAD_ASSERT(n_ >= model::kQuadRotorCount && n_ <= kMaxRotors, "rotor count out of range");
  // eq. (55) from the rotor geometry, and eq. (54) with the signs restored (paper_notes §2):
  // the exact inverse of (55) for N = 4 (for the X frame w_i^2 = T/(4k) + s1 tau1/(4kl) +
  // s2 tau2/(4kl) + s3 tau3/(4b)), the pseudo-inverse for N > 4.
  const model::MixerMatrix M = model::mixer_matrix_eq55(vp);
  const model::MixerInverse M_inv = model::mixer_inverse_eq54(M);
  B_.leftCols(n_) = M;
  B_inv_.topRows(n_) = M_inv;
  if (n_ == model::kQuadRotorCount) {
    M_ = M;
    M_inv_ = M_inv;
  }
  s_max_ = vp.rotor_speed_max * vp.rotor_speed_max;
  AWQUAD_ASSERT((B_ * B_inv_ - Mat4::Identity()).cwiseAbs().maxCoeff() < 1e-9,
                "mixer inverse is not exact");
}

namespace {

// The helpers of apply(), clip() and output(), inlined into apply(): the products written out
// (mat4_times: Eigen's bits), the record built in place, the saturation test two rotors per
// vector (Double2; the same comparisons as one by one). Once per control step on every
// saturating run. The quadrotor's (4x4) forms first, then the kMaxRotors-wide ones.

[[gnu::always_inline]] inline Vec4 clip_to(const Vec4& s, double s_max) {
  return s.cwiseMax(0.0).cwiseMin(s_max);
}

[[gnu::always_inline]] inline void make_output(const Vec4& u_cmd, const Vec4& s_cmd,
                                               const Vec4& s_app, const Vec4& u_app,
                                               double s_max, ActuatorOutput& out) {
  Double2 lo, hi;
  __builtin_memcpy(&lo, s_cmd.data(), sizeof lo);
  __builtin_memcpy(&hi, s_cmd.data() + 2, sizeof hi);
  const auto outside = (lo < 0.0) | (lo > s_max) | (hi < 0.0) | (hi > s_max);
  Vec4 w_app;
  for (int i = 0; i < 4; ++i) w_app[i] = signed_sqrt(s_app[i]);
  // Every input is read before out is written (u_cmd may be out.u_cmd).
  const Vec4 deadzone = u_cmd - u_app;
  out.u_cmd = u_cmd;
  out.s_cmd.head<4>() = s_cmd;
  out.s_app.head<4>() = s_app;
  out.w_app.head<4>() = w_app;
  out.u_app = u_app;
  out.deadzone = deadzone;
  out.any_rotor_saturated = (outside[0] | outside[1]) != 0;
}

[[gnu::always_inline]] inline RotorVec clip_to(const RotorVec& s, double s_max) {
  return s.cwiseMax(0.0).cwiseMin(s_max);
}

void make_output_n(const Vec4& u_cmd, const RotorVec& s_cmd, const RotorVec& s_app,
                   const Vec4& u_app, double s_max, ActuatorOutput& out) {
  // Entries N.. are zero, inside [0, s_max], and their square root is zero.
  bool outside = false;
  RotorVec w_app;
  for (int i = 0; i < kMaxRotors; ++i) {
    outside = outside || s_cmd[i] < 0.0 || s_cmd[i] > s_max;
    w_app[i] = signed_sqrt(s_app[i]);
  }
  const Vec4 deadzone = u_cmd - u_app;
  out.u_cmd = u_cmd;
  out.s_cmd = s_cmd;
  out.s_app = s_app;
  out.w_app = w_app;
  out.u_app = u_app;
  out.deadzone = deadzone;
  out.any_rotor_saturated = outside;
}

}  // namespace

RotorVec Mixer::mix(const Vec4& u) const {
  if (n_ != model::kQuadRotorCount) return B_inv_ * u;
  RotorVec s = RotorVec::Zero();
  s.head<4>() = mat4_times(M_inv_, u);
  return s;
}

Vec4 Mixer::channels(const RotorVec& s) const {
  if (n_ != model::kQuadRotorCount) return B_ * s;
  return mat4_times(M_, s.head<4>());
}

RotorVec Mixer::clip(const RotorVec& s) const { return clip_to(s, s_max_); }

Vec4 Mixer::saturate(const Vec4& u_cmd) const {
  if (n_ != model::kQuadRotorCount) return B_ * clip_to(RotorVec(B_inv_ * u_cmd), s_max_);
  return mat4_times(M_, clip_to(mat4_times(M_inv_, u_cmd), s_max_));
}

void Mixer::apply_n(const Vec4& u_cmd, bool saturate_rotors, ActuatorOutput& out) const {
  const RotorVec s_cmd = B_inv_ * u_cmd;
  if (!saturate_rotors) {
    make_output_n(u_cmd, s_cmd, s_cmd, u_cmd, s_max_, out);
    return;
  }
  const RotorVec s_app = clip_to(s_cmd, s_max_);
  make_output_n(u_cmd, s_cmd, s_app, B_ * s_app, s_max_, out);
}

void Mixer::apply_into(const Vec4& u_cmd, bool saturate_rotors, ActuatorOutput& out) const {
  if (n_ != model::kQuadRotorCount) [[unlikely]] {
    apply_n(u_cmd, saturate_rotors, out);
    return;
  }
  const Vec4 s_cmd = mat4_times(M_inv_, u_cmd);
  if (!saturate_rotors) {
    make_output(u_cmd, s_cmd, s_cmd, u_cmd, s_max_, out);
    return;
  }
  const Vec4 s_app = clip_to(s_cmd, s_max_);
  make_output(u_cmd, s_cmd, s_app, mat4_times(M_, s_app), s_max_, out);
}

ActuatorOutput Mixer::apply(const Vec4& u_cmd, bool saturate_rotors) const {
  ActuatorOutput out;
  apply_into(u_cmd, saturate_rotors, out);
  return out;
}

ActuatorOutput Mixer::output(const Vec4& u_cmd, const RotorVec& s_cmd, const RotorVec& s_app,
                             const Vec4& u_app) const {
  ActuatorOutput out;
  make_output_n(u_cmd, s_cmd, s_app, u_app, s_max_, out);
  return out;
}

}  // namespace awquad::actuation
