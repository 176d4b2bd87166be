#include "awquad/actuation/allocator.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>

#include "awquad/math/assert.hpp"
#include "awquad/math/error.hpp"

namespace awquad::actuation {
namespace {

// Channel indices of u = [T, tau1, tau2, tau3].
constexpr int kThrust = 0, kRoll = 1, kPitch = 2, kYaw = 3;

/// Gain k (in the channel's unit) such that s + k c removes as much of the violation of
/// [lo, hi] as one step can: k_min + k_max over the rotors outside the bounds (PX4's
/// computeDesaturationGain, described in allocator.hpp).
double desaturation_gain(const RotorVec& c, const RotorVec& s, double lo, double hi) {
  double k_min = 0.0, k_max = 0.0;
  for (int i = 0; i < kMaxRotors; ++i) {  // entries N.. have c = 0
    if (c[i] == 0.0) continue;  // this rotor cannot help along c
    double k = 0.0;
    if (s[i] < lo)
      k = (lo - s[i]) / c[i];
    else if (s[i] > hi)
      k = (hi - s[i]) / c[i];
    else
      continue;
    k_min = std::min(k_min, k);
    k_max = std::max(k_max, k);
  }
  return k_min + k_max;
}

/// One desaturation along column c (PX4's desaturateActuators): a full step, then half of the
/// recomputed step. With reduce_only (thrust column, airmode off) a first step that would raise
/// the channel is skipped altogether.
void desaturate(RotorVec& s, const RotorVec& c, double lo, double hi, bool reduce_only) {
  const double k1 = desaturation_gain(c, s, lo, hi);
  if (reduce_only && k1 > 0.0) return;
  s += k1 * c;
  const double k2 = 0.5 * desaturation_gain(c, s, lo, hi);
  s += k2 * c;
}

/// PX4 sequential desaturation; airmode = MC_AIRMODE 1 (roll/pitch), else MC_AIRMODE 0.
RotorVec allocate_px4(const Mixer& mixer, const Vec4& u, bool airmode, double yaw_headroom) {
  const MixInvMat& A = mixer.effectiveness_inverse();
  const double s_max = mixer.s_max();
  const RotorVec c_thrust = A.col(kThrust), c_roll = A.col(kRoll), c_pitch = A.col(kPitch),
                 c_yaw = A.col(kYaw);
  // Thrust, roll and pitch first; yaw is mixed afterwards with what is left.
  RotorVec s = u[kThrust] * c_thrust + u[kRoll] * c_roll + u[kPitch] * c_pitch;
  if (airmode) {
    desaturate(s, c_thrust, 0.0, s_max, /*reduce_only=*/false);
  } else {
    desaturate(s, c_thrust, 0.0, s_max, /*reduce_only=*/true);
    desaturate(s, c_roll, 0.0, s_max, false);
    desaturate(s, c_pitch, 0.0, s_max, false);
  }
  // mixYaw: add yaw, give it up first (against a raised upper bound), then pay for the yaw
  // that went over the top with thrust (reduce only).
  s += u[kYaw] * c_yaw;
  desaturate(s, c_yaw, 0.0, s_max + yaw_headroom * s_max, false);
  desaturate(s, c_thrust, 0.0, s_max, /*reduce_only=*/true);
  return mixer.clip(s);
}

/// Crazyflie powerDistributionCap: shift down by the excess of the largest rotor, then clip.
RotorVec allocate_uniform(const Mixer& mixer, const Vec4& u) {
  RotorVec s = mixer.mix(u);
  const int n = mixer.rotor_count();
  const double excess = s.head(n).maxCoeff() - mixer.s_max();
  if (excess > 0.0) s.head(n).array() -= excess;
  return mixer.clip(s);
}

}  // namespace

std::string_view allocation_strategy_name(AllocationStrategy s) {
  switch (s) {
    case AllocationStrategy::Clip:
      return "clip";
    case AllocationStrategy::Px4:
      return "px4";
    case AllocationStrategy::Px4Airmode:
      return "px4_airmode";
    case AllocationStrategy::Uniform:
      return "uniform";
  }
  AWQUAD_ASSERT(false, "unknown allocation strategy");
}

void AllocationConfig::validate(const std::string& prefix) const {
  const int k = static_cast<int>(strategy);
  if (k < 0 || k > static_cast<int>(AllocationStrategy::Uniform))
    throw InputError(
        fmt::format("{}.allocation = {}: expected clip, px4, px4_airmode or uniform", prefix, k));
  require_in_range(prefix + ".px4_yaw_headroom", px4_yaw_headroom, 0.0, 1.0);
}

RotorVec allocate(const Mixer& mixer, const AllocationConfig& config, const Vec4& u_cmd) {
  switch (config.strategy) {
    case AllocationStrategy::Clip:
      return mixer.clip(mixer.mix(u_cmd));
    case AllocationStrategy::Px4:
      return allocate_px4(mixer, u_cmd, /*airmode=*/false, config.px4_yaw_headroom);
    case AllocationStrategy::Px4Airmode:
      return allocate_px4(mixer, u_cmd, /*airmode=*/true, config.px4_yaw_headroom);
    case AllocationStrategy::Uniform:
      return allocate_uniform(mixer, u_cmd);
  }
  AWQUAD_ASSERT(false, "unknown allocation strategy");
}

RotorVec allocate(const Mixer& mixer, AllocationStrategy strategy, const Vec4& u_cmd) {
  AllocationConfig config;
  config.strategy = strategy;
  return allocate(mixer, config, u_cmd);
}

ActuatorOutput apply_allocation(const Mixer& mixer, const AllocationConfig& config,
                                const Vec4& u_cmd) {
  const RotorVec s_app = allocate(mixer, config, u_cmd);
  return mixer.output(u_cmd, mixer.mix(u_cmd), s_app, mixer.channels(s_app));
}

std::unique_ptr<Allocator> make_allocator(const Mixer& mixer, const AllocationConfig& config,
                                          bool saturation) {
  if (!saturation) return std::make_unique<UnsaturatedAllocator>(mixer);
  switch (config.strategy) {
    case AllocationStrategy::Clip:
      return std::make_unique<ClipAllocator>(mixer);
    case AllocationStrategy::Px4:
      return std::make_unique<Px4Allocator>(mixer, /*airmode=*/false, config.px4_yaw_headroom);
    case AllocationStrategy::Px4Airmode:
      return std::make_unique<Px4Allocator>(mixer, /*airmode=*/true, config.px4_yaw_headroom);
    case AllocationStrategy::Uniform:
      return std::make_unique<UniformAllocator>(mixer);
  }
  AWQUAD_ASSERT(false, "unknown allocation strategy");
}

AllocatorRegistry& allocator_registry() {
  // Built on first use, never destroyed (a factory may be looked up during static teardown).
  static AllocatorRegistry& reg = *[] {
    auto* r = new AllocatorRegistry("allocator");
    for (const AllocationStrategy s : {AllocationStrategy::Clip, AllocationStrategy::Px4,
                                       AllocationStrategy::Px4Airmode, AllocationStrategy::Uniform}) {
      static constexpr const char* kDoc[] = {
          "rotor-by-rotor clipping, the paper's saturation (Remark 5)",
          "PX4's sequential desaturation, airmode off (MC_AIRMODE = 0)",
          "PX4's sequential desaturation, roll/pitch airmode (MC_AIRMODE = 1)",
          "the Crazyflie's uniform shift down by the excess of the largest rotor"};
      r->add({std::string(allocation_strategy_name(s)), kDoc[static_cast<int>(s)], {},
              [s](const AllocatorContext& ctx) {
                return make_allocator(ctx.mixer, AllocationConfig{s, ctx.px4_yaw_headroom}, true);
              }});
    }
    return r;
  }();
  return reg;
}

void register_allocator(std::string name, std::string doc, AllocatorFactory make) {
  allocator_registry().add({std::move(name), std::move(doc), {}, std::move(make)});
}

std::unique_ptr<Allocator> make_allocator(const AllocatorContext& ctx, std::string_view name,
                                          bool saturation, std::string_view field) {
  const auto& e = allocator_registry().find(field, name);  // checked even when unsaturated
  if (!saturation) return std::make_unique<UnsaturatedAllocator>(ctx.mixer);
  std::unique_ptr<Allocator> a = e.make(ctx);
  AWQUAD_ASSERT(a != nullptr, "an allocator factory returned no allocator");
  return a;
}

}  // namespace awquad::actuation
