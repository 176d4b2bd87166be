#pragma once
/// @file Control allocation strategies: how a commanded channel vector u = [T, tau1, tau2, tau3]
/// ([N], [N m] x3) becomes squared rotor speeds s = [w1^2 .. wN^2] in the box [0, w_max^2]^N
/// [rad^2/s^2] when M^+ u does not fit (docs/models.md, "Allocation").
///
/// All strategies use the mixer's M (eq. 55, 4xN, PX4's effectiveness matrix) and its right
/// inverse M^+ (corrected eq. 54: M^-1 for N = 4, the pseudo-inverse for N > 4, as PX4's
/// ControlAllocationPseudoInverse). Clip and Uniform return s = M^+ u whenever it lies in
/// [0, w_max^2]^N; Px4 and Px4Airmode do when its yaw-free part fits too (below). They differ
/// in what they give up when the command does not fit:
///
///  - Clip: rotor-by-rotor clipping, the paper's saturation (Remark 5); what Mixer::apply does.
///  - Px4: PX4's multicopter sequential desaturation with airmode disabled (MC_AIRMODE = 0),
///    as in PX4-Autopilot src/modules/control_allocator/ControlAllocation/
///    ControlAllocationSequentialDesaturation.cpp (mixAirmodeDisabled + mixYaw):
///      1. mix thrust, roll and pitch (no yaw);
///      2. desaturate along the thrust column, but only by *reducing* thrust;
///      3. desaturate along the roll column, then along the pitch column;
///      4. add yaw, desaturate along the yaw column against an upper bound raised by
///         `px4_yaw_headroom` x (w_max^2 - 0) ("allow some yaw response at maximum thrust";
///         0.15 is hard-coded in the revision read, PX4-Autopilot commit 1bbd116, later
///         revisions make it a parameter);
///      5. desaturate along the thrust column again, reducing thrust only;
///      6. clip to [0, w_max^2].
///    So roll/pitch keep priority over thrust, thrust is never raised, yaw goes first.
///    Because yaw is mixed last, a feasible command whose yaw part is what keeps a rotor below
///    w_max^2 is still desaturated in step 2 (PX4 does the same): px4 is exact when both
///    M^-1 u and its yaw-free part M^-1 [T, tau1, tau2, 0] fit.
///  - Px4Airmode: the same with MC_AIRMODE = 1 (mixAirmodeRP + mixYaw): step 2 may move
///    thrust both ways (raise it to keep roll/pitch at low thrust) and step 3 is skipped.
///  - Uniform: the Crazyflie stock power distribution (bitcraze/crazyflie-firmware
///    src/modules/src/power_distribution_quadrotor.c, powerDistributionCap): if the largest
///    rotor command exceeds w_max^2, shift all N down by the excess (the differences, i.e.
///    the torques, survive); then clip below at 0 (the idle thrust, 0 here).
///
/// One desaturation step along a column c of M^-1 (PX4's desaturateActuators /
/// computeDesaturationGain): for every rotor i outside [lo, hi], the gain k_i that puts it on
/// the violated bound, (bound - s_i) / c_i; with k_min = min(0, min k_i) and
/// k_max = max(0, max k_i), s += (k_min + k_max) c; then once more with half the recomputed
/// gain, which balances a violation on both bounds. The gain is in the channel's unit ([N] for
/// thrust, [N m] for torques), so the step changes only that channel of M s. PX4 skips rotors
/// whose normalised effectiveness is below 0.2; every entry of a column of the symmetric X
/// mixer has the same magnitude, so that test never fires there, and it is omitted for every N.
#include <functional>
#include <memory>
#include <string>
#include <string_view>

#include "awquad/actuation/mixer.hpp"
#include "awquad/math/registry.hpp"

namespace awquad::actuation {

enum class AllocationStrategy { Clip, Px4, Px4Airmode, Uniform };

/// Scenario name of a strategy: "clip", "px4", "px4_airmode", "uniform" (its allocator_registry()
/// name).
std::string_view allocation_strategy_name(AllocationStrategy s);

struct AllocationConfig {
  AllocationStrategy strategy = AllocationStrategy::Clip;  ///< the paper's saturation
  /// Px4/Px4Airmode only: extra headroom above w_max^2 allowed while desaturating yaw, as a
  /// fraction of the rotor range (PX4 hard-codes 0.15), in [0, 1] [-].
  double px4_yaw_headroom = 0.15;

  /// Throws InputError "<prefix>.<field> = <value>: expected ..." for a value out of range.
  void validate(const std::string& prefix = "actuation") const;
};

/// Applied squared rotor speeds s_app in [0, w_max^2]^N [rad^2/s^2] for the command u_cmd
/// (entries N.. zero). Equals mixer.mix(u_cmd) = M^+ u_cmd exactly when that lies within the
/// limits. Allocates nothing.
RotorVec allocate(const Mixer& mixer, const AllocationConfig& config, const Vec4& u_cmd);
/// Same with the default options for `strategy`.
RotorVec allocate(const Mixer& mixer, AllocationStrategy strategy, const Vec4& u_cmd);

/// Full actuation through an allocator, with Mixer::apply's fields: s_cmd = M^+ u_cmd,
/// s_app = allocate(...), w_app = sqrt(s_app), u_app = M s_app, deadzone = u_cmd - u_app
/// (the AWC deadzone is commanded minus achieved whatever the allocator),
/// any_rotor_saturated = some s_cmd outside [0, w_max^2]. With Clip it equals
/// mixer.apply(u_cmd, true). (An unsaturated run, case 1, keeps using mixer.apply(u, false).)
ActuatorOutput apply_allocation(const Mixer& mixer, const AllocationConfig& config,
                                const Vec4& u_cmd);

/// The allocator interface: what the closed loop applies a controller's command through.
/// apply() writes Mixer::output's record (u_cmd, s_cmd = M^+ u_cmd, s_app, w_app, u_app,
/// deadzone Dz = u_cmd - u_app, any_rotor_saturated), every field, and must not allocate.
/// (Which AWC loop a controller closes is the case's concern, not the allocator's:
/// ControllerContext::exact_awc_loop.)
class Allocator {
 public:
  virtual ~Allocator() = default;
  /// The record for u_cmd, written into out (ClosedLoop passes its step record, filled in
  /// place). u_cmd may be out.u_cmd.
  virtual void apply(const Vec4& u_cmd, ActuatorOutput& out) const = 0;
};

/// a.apply(u_cmd, out) into a fresh record, returned (a convenience for tests and scripts).
inline ActuatorOutput apply(const Allocator& a, const Vec4& u_cmd) {
  ActuatorOutput out;
  a.apply(u_cmd, out);
  return out;
}

/// Case 1: rotors that do not saturate; the command is applied as M M^+ u (Mixer::apply(u, false)).
class UnsaturatedAllocator final : public Allocator {
 public:
  explicit UnsaturatedAllocator(const Mixer& mixer) : mixer_(mixer) {}
  void apply(const Vec4& u_cmd, ActuatorOutput& out) const override {
    mixer_.apply_into(u_cmd, false, out);
  }

 private:
  Mixer mixer_;
};

/// The paper's saturation: rotor-by-rotor clip (Remark 5), Mixer::apply(u, true).
class ClipAllocator final : public Allocator {
 public:
  explicit ClipAllocator(const Mixer& mixer) : mixer_(mixer) {}
  void apply(const Vec4& u_cmd, ActuatorOutput& out) const override {
    mixer_.apply_into(u_cmd, true, out);
  }

 private:
  Mixer mixer_;
};

/// PX4's sequential desaturation, airmode off (px4) or roll/pitch airmode (px4_airmode).
class Px4Allocator final : public Allocator {
 public:
  Px4Allocator(const Mixer& mixer, bool airmode, double yaw_headroom)
      : mixer_(mixer),
        config_{airmode ? AllocationStrategy::Px4Airmode : AllocationStrategy::Px4, yaw_headroom} {}
  void apply(const Vec4& u_cmd, ActuatorOutput& out) const override {
    out = apply_allocation(mixer_, config_, u_cmd);
  }

 private:
  Mixer mixer_;
  AllocationConfig config_;
};

/// The Crazyflie's uniform shift down by the excess of the largest rotor.
class UniformAllocator final : public Allocator {
 public:
  explicit UniformAllocator(const Mixer& mixer) : mixer_(mixer) {
    config_.strategy = AllocationStrategy::Uniform;
  }
  void apply(const Vec4& u_cmd, ActuatorOutput& out) const override {
    out = apply_allocation(mixer_, config_, u_cmd);
  }

 private:
  Mixer mixer_;
  AllocationConfig config_;
};

/// The allocator of a case: UnsaturatedAllocator when the rotors do not saturate, else the
/// one `config` names (built once per loop, not per step).
std::unique_ptr<Allocator> make_allocator(const Mixer& mixer, const AllocationConfig& config,
                                          bool saturation);

// ---- Allocators by name: `[[cases]] allocation = "<name>"` ----------------------------------

/// What an allocator factory is built from: the vehicle's mixer (M, M^+, N, w_max) and the
/// scenario's `actuation.px4_yaw_headroom`.
struct AllocatorContext {
  const Mixer& mixer;
  double px4_yaw_headroom = 0.15;
};

/// Builds the allocator of one case (called when a ClosedLoop is built, never per step).
using AllocatorFactory = std::function<std::unique_ptr<Allocator>(const AllocatorContext&)>;
using AllocatorRegistry = Registry<AllocatorFactory>;

/// The scenario name of the paper's saturation, the default allocation.
inline constexpr const char* kPaperAllocation = "clip";

/// The process-wide registry of allocators: "clip", "px4", "px4_airmode", "uniform" from the
/// start. An allocator takes no [<part>.params]: its settings are scenario keys.
AllocatorRegistry& allocator_registry();

/// Registers an allocator under `name` (a safe name). Throws InputError if the name is taken or
/// not safe. A scenario's case names it as `allocation = "<name>"`.
void register_allocator(std::string name, std::string doc, AllocatorFactory make);

/// The allocator of a case: UnsaturatedAllocator when the rotors do not saturate, else the
/// registered allocator `name` (InputError naming `field` and the registered names when there
/// is none).
std::unique_ptr<Allocator> make_allocator(const AllocatorContext& ctx, std::string_view name,
                                          bool saturation, std::string_view field = "allocation");

}  // namespace awquad::actuation
