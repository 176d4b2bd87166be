#include "awquad/actuation/mixer.hpp"

#include <cmath>

#include "awquad/math/assert.hpp"
#include "awquad/math/small_products.hpp"

namespace awquad::actuation {

Mixer::Mixer(const model::VehicleParams& vp)
    // eq. (55) from the rotor geometry, and eq. (54) with the signs restored (paper_notes §2):
    // the exact inverse of (55). For the X frame w_i^2 = T/(4k) + s1 tau1/(4kl) + s2 tau2/(4kl)
    // + s3 tau3/(4b).
    : M_(model::mixer_matrix_eq55(vp)), M_inv_(model::mixer_inverse_eq54(M_)) {
  s_max_ = vp.rotor_speed_max * vp.rotor_speed_max;
  AWQUAD_ASSERT((M_ * M_inv_ - Mat4::Identity()).cwiseAbs().maxCoeff() < 1e-9,
                "mixer inverse is not exact");
}

namespace {

// The helpers of apply(), clip() and output(), inlined into apply(): the products written out
// (mat4_times: Eigen's bits), the record built in place, the saturation test two rotors per
// vector (Double2; the same comparisons as one by one). Once per control step on every
// saturating run.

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
  out.s_cmd = s_cmd;
  out.s_app = s_app;
  out.w_app = w_app;
  out.u_app = u_app;
  out.deadzone = deadzone;
  out.any_rotor_saturated = (outside[0] | outside[1]) != 0;
}

}  // namespace

Vec4 Mixer::clip(const Vec4& s) const { return clip_to(s, s_max_); }

Vec4 Mixer::saturate(const Vec4& u_cmd) const {
  return mat4_times(M_, clip_to(mat4_times(M_inv_, u_cmd), s_max_));
}

void Mixer::apply_into(const Vec4& u_cmd, bool saturate_rotors, ActuatorOutput& out) const {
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

ActuatorOutput Mixer::output(const Vec4& u_cmd, const Vec4& s_cmd, const Vec4& s_app,
                             const Vec4& u_app) const {
  ActuatorOutput out;
  make_output(u_cmd, s_cmd, s_app, u_app, s_max_, out);
  return out;
}

}  // namespace awquad::actuation
