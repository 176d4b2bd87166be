#include "awquad/model/rotor_faults.hpp"

#include <fmt/format.h>

#include <algorithm>

#include "awquad/math/error.hpp"

namespace awquad::model {

void RotorFault::validate(const std::string& prefix, int rotor_count) const {
  validate_fields(*this, prefix);
  if (rotor > rotor_count)
    throw InputError(
        fmt::format("{}.rotor = {}: expected a rotor of the vehicle, 1 to {} (it has {} rotors)",
                    prefix, rotor, rotor_count, rotor_count));
}

double RotorFault::effectiveness_at(double t_s) const {
  if (t_s < start_s) return 1.0;
  if (ramp_s <= 0.0) return effectiveness;
  const double progress = std::min(1.0, (t_s - start_s) / ramp_s);
  return 1.0 - (1.0 - effectiveness) * progress;
}

RotorVec rotor_effectiveness(const std::vector<RotorFault>& faults, int rotor_count, double t_s) {
  RotorVec eta = RotorVec::Zero();
  eta.head(rotor_count).setOnes();
  for (const RotorFault& f : faults) eta[f.rotor - 1] *= f.effectiveness_at(t_s);
  return eta;
}

}  // namespace awquad::model
