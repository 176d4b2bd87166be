#pragma once
/// @file Rotor faults: a rotor that loses part or all of its effectiveness at a time
/// (docs/models.md, "Rotor faults"; `[[faults]]` in docs/scenario.md).
///
/// A fault scales rotor i's thrust k w_i^2 and its drag torque b w_i^2 by its effectiveness
/// eta_i(t) in [0, 1] (0: total loss, a broken propeller or a dead motor; 0.5: half the thrust,
/// e.g. a chipped blade or a weak ESC). The plant gets u = M diag(eta) s instead of M s
/// (eq. 55): the fault is in the vehicle, not in the controller or the allocator, which keep
/// assuming healthy rotors. With a ramp the loss is linear in time from eta = 1 at `start` to
/// `effectiveness` at `start + ramp`:
///   eta(t) = 1                                        for t < start
///          = 1 - (1 - effectiveness) min(1, (t - start) / ramp)   otherwise (ramp > 0)
///          = effectiveness                            for t >= start (ramp = 0)
/// Several faults on one rotor multiply. Effectiveness faults of this kind (a multiplicative
/// loss per actuator) are the standard actuator-fault model of fault-tolerant multirotor
/// control, e.g. PX4's failure injection (`failure motor off`) for total loss and the
/// "loss of effectiveness" faults of Zhang & Jiang, Annual Reviews in Control 32 (2008).
#include <string>
#include <vector>

#include "awquad/math/params.hpp"
#include "awquad/math/rotation.hpp"

namespace awquad::model {

struct RotorFault {
  int rotor = 1;               ///< the rotor, 1..N (the order of [[vehicle.rotors]]) [-]
  double start_s = 0.0;        ///< when the loss begins [s]
  double effectiveness = 0.0;  ///< what is left, eta in [0, 1] (0: total loss) [-]
  double ramp_s = 0.0;         ///< how long the loss takes (0: at once) [s]

  /// The [[faults]] keys (math/params.hpp): TOML key, member, unit, range (docs/scenario.md).
  static constexpr auto fields() {
    using F = RotorFault;
    return std::tuple{
        field("rotor", &F::rotor, "1", Range::closed(1.0, static_cast<double>(kMaxRotors)),
              "the rotor that fails, 1..N in the order of the rotor vector"),
        field("start", &F::start_s, "s", Range::closed(0.0, 1e6), "when the loss begins"),
        field("effectiveness", &F::effectiveness, "1", Range::closed(0.0, 1.0),
              "the share of thrust and drag torque left (0: total loss)"),
        field("ramp", &F::ramp_s, "s", Range::closed(0.0, 1e6),
              "duration of a linear loss from 1 to effectiveness (0: at once)"),
    };
  }

  /// Throws InputError naming the field if a value is out of range or the rotor is not one of
  /// the vehicle's rotor_count rotors.
  void validate(const std::string& prefix, int rotor_count) const;
  /// eta(t) of this fault [-].
  double effectiveness_at(double t_s) const;
};

/// The effectiveness of each rotor at t_s (the product of the faults on it; 1 without one;
/// entries rotor_count.. are zero) [-]. Allocates nothing.
RotorVec rotor_effectiveness(const std::vector<RotorFault>& faults, int rotor_count, double t_s);

}  // namespace awquad::model
