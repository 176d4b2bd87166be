#include "awquad/guidance/command_shaping.hpp"

#include "awquad/math/assert.hpp"

namespace awquad::guidance {

namespace {
// x scaled to norm at most r (r >= 0).
Vec3 clip_norm(const Vec3& x, double r) {
  const double n = x.norm();
  return n > r ? Vec3(x * (r / n)) : x;
}
}  // namespace

CommandShaper::CommandShaper(double dt_s, const CommandLimits& limits) : dt_(dt_s) {
  AWQUAD_ASSERT(dt_s > 0.0, "command shaper: dt must be positive");
  if (!limits.max_accel_m_s2) {
    AWQUAD_ASSERT(!limits.max_jerk_m_s3,
                  "command shaper: a jerk limit needs an acceleration limit");
    return;
  }
  a_max_ = *limits.max_accel_m_s2;
  AWQUAD_ASSERT(a_max_ > 0.0, "command shaper: max_accel must be positive");
  if (limits.max_jerk_m_s3) {
    j_max_ = *limits.max_jerk_m_s3;
    AWQUAD_ASSERT(j_max_ > 0.0, "command shaper: max_jerk must be positive");
    w_ = j_max_ / a_max_;
  }
}

void CommandShaper::reset(const Vec3& v0_W) {
  v_W_ = v0_W;
  a_W_.setZero();
}

const Vec3& CommandShaper::step(const Vec3& v_r_W) {
  AWQUAD_ASSERT(active(), "command shaper: step() without limits");
  if (j_max_ == 0.0) {
    const Vec3 dv = clip_norm(v_r_W - v_W_, a_max_ * dt_);
    v_W_ += dv;
    a_W_ = dv / dt_;
    return v_W_;
  }
  const Vec3 jerk = clip_norm(w_ * w_ * (v_r_W - v_W_) - 2.0 * w_ * a_W_, j_max_);
  a_W_ = clip_norm(a_W_ + jerk * dt_, a_max_);
  v_W_ += a_W_ * dt_;
  return v_W_;
}

}  // namespace awquad::guidance
