#include "awquad/model/vehicle_params.hpp"

#include <fmt/format.h>

#include <Eigen/LU>
#include <Eigen/SVD>
#include <cmath>

#include "awquad/math/error.hpp"

namespace awquad::model {

namespace {

/// Largest |coordinate| of a rotor position [m].
constexpr double kMaxRotorCoordinate_m = 100.0;
/// Smallest singular value of the row-normalised M, relative to the largest, for M to count
/// as invertible (a condition number below 1e4 keeps M M^-1 = I to about 1e-11).
constexpr double kMinRelativeSingularValue = 1e-4;

const char* channel_name(int j) {
  static constexpr const char* names[4] = {"thrust T", "roll torque tau1", "pitch torque tau2",
                                           "yaw torque tau3"};
  return names[j];
}

/// Throws InputError when M of eq. (55) has a zero row or is (nearly) singular, naming the
/// channels the rotors cannot produce independently.
void require_allocable(const std::string& field, const MixerMatrix& M) {
  MixerMatrix N = M;
  const int n_rotors = static_cast<int>(M.cols());
  for (int j = 0; j < 4; ++j) {
    const double n = M.row(j).norm();
    if (n == 0.0)
      throw InputError(fmt::format(
          "{}: no rotor produces {} (row {} of the mixer M of eq. (55) is zero; {}): expected "
          "rotor positions and spins that give thrust, roll, pitch and yaw torque",
          field, channel_name(j), j + 1,
          j == 1   ? "every rotor has y = 0"
          : j == 2 ? "every rotor has x = 0"
                   : "check the coefficients"));
    N.row(j) /= n;
  }
  const Eigen::JacobiSVD<MixerMatrix> svd(N, Eigen::ComputeFullU);
  const Vec4 sv = svd.singularValues();
  if (sv[3] > kMinRelativeSingularValue * sv[0]) return;
  int rank = 0;
  for (int j = 0; j < 4; ++j) rank += sv[j] > kMinRelativeSingularValue * sv[0] ? 1 : 0;
  // The left null vector: the combination of channels that no rotor speeds can change.
  const Vec4 c = svd.matrixU().col(3);
  std::string combo;
  for (int j = 0; j < 4; ++j)
    if (std::abs(c[j]) > 1e-6) combo += fmt::format("{}{}", combo.empty() ? "" : ", ", channel_name(j));
  int same_spin = 0;
  for (int i = 0; i < n_rotors; ++i) same_spin += M(3, i) > 0.0 ? 1 : -1;
  throw InputError(fmt::format(
      "{}: the mixer M of eq. (55) is singular (rank {} of 4), so {} cannot be commanded "
      "independently{}: expected rotor positions and spins for which M has rank 4 (eq. (54)), "
      "e.g. two rotors of each spin, not all on one line",
      field, rank, combo,
      std::abs(same_spin) == n_rotors ? " (every rotor has the same spin)" : ""));
}

/// Whether row j of M has non-zero entries of one magnitude, and how many.
int uniform_row_count(const MixerMatrix& M, int j) {
  double m = 0.0;
  int n = 0;
  for (int i = 0; i < M.cols(); ++i) {
    const double a = std::abs(M(j, i));
    if (a == 0.0) continue;
    if (n > 0 && a != m) return 0;
    m = a;
    ++n;
  }
  return n;
}

}  // namespace

std::vector<Rotor> x_frame_rotors(double l) {
  return {Rotor{Vec3(l, -l, 0.0), +1}, Rotor{Vec3(l, l, 0.0), -1}, Rotor{Vec3(-l, l, 0.0), +1},
          Rotor{Vec3(-l, -l, 0.0), -1}};
}

std::vector<Rotor> VehicleParams::rotor_layout() const {
  if (rotors.empty()) return x_frame_rotors(arm_length_m);
  return rotors;
}

MixerMatrix mixer_matrix_eq55(const VehicleParams& vp) {
  const double k = vp.thrust_coeff, b = vp.drag_coeff;
  const std::vector<Rotor> rotors = vp.rotor_layout();
  const int n = static_cast<int>(rotors.size());
  MixerMatrix M(4, n);
  for (int i = 0; i < n; ++i) {
    const Rotor& r = rotors[static_cast<std::size_t>(i)];
    // The thrust -k w^2 e3 at p gives the torque p x (-k w^2 e3) = k w^2 (-y, x, 0).
    M(0, i) = k;
    M(1, i) = -r.position_B.y() * k;
    M(2, i) = r.position_B.x() * k;
    M(3, i) = r.spin > 0 ? b : -b;
  }
  return M;
}

MixerInverse mixer_inverse_eq54(const MixerMatrix& M) {
  const int n_rotors = static_cast<int>(M.cols());
  bool structured = true;
  for (int j = 0; j < 4 && structured; ++j) {
    structured = uniform_row_count(M, j) > 0;
    for (int q = j + 1; q < 4 && structured; ++q) structured = M.row(j).dot(M.row(q)) == 0.0;
  }
  if (!structured) {
    if (n_rotors == kQuadRotorCount) return Mat4(M).partialPivLu().inverse();
    const Mat4 MMt = M * M.transpose();  // symmetric positive definite for rank 4
    return M.transpose() * MMt.partialPivLu().inverse();
  }
  // M M^T is diagonal with n_j m_j^2, so M^+ = M^T (M M^T)^-1 has entries 1 / (n_j M(j, i)).
  MixerInverse inv = MixerInverse::Zero(n_rotors, 4);
  for (int j = 0; j < 4; ++j) {
    const double n = uniform_row_count(M, j);
    for (int i = 0; i < n_rotors; ++i)
      if (M(j, i) != 0.0) inv(i, j) = 1.0 / (n * M(j, i));
  }
  return inv;
}

void VehicleParams::validate(const std::string& p) const {
  validate_fields(*this, p);
  for (std::size_t i = 0; i < rotors.size(); ++i) {
    const std::string r = fmt::format("{}.rotors[{}]", p, i);
    for (int j = 0; j < 3; ++j)
      require_in_range(fmt::format("{}.position_B[{}]", r, j), rotors[i].position_B[j],
                       -kMaxRotorCoordinate_m, kMaxRotorCoordinate_m);
    if (rotors[i].spin != 1 && rotors[i].spin != -1)
      throw InputError(fmt::format(
          "{}.spin = {}: expected 1 (counter-clockwise seen from above, +b yaw torque) or -1 "
          "(clockwise, -b)",
          r, rotors[i].spin));
  }
  if (!rotors.empty() && (rotors.size() < static_cast<std::size_t>(kQuadRotorCount) ||
                          rotors.size() > static_cast<std::size_t>(kMaxRotors)))
    throw InputError(fmt::format(
        "{}.rotors: {} rotor(s) given: expected {} to {} [[{}.rotors]] tables (four channels "
        "need at least four rotors; leave them out for the paper's X frame)",
        p, rotors.size(), kQuadRotorCount, kMaxRotors, p));
  const std::string field = rotors.empty() ? p + ".arm_length" : p + ".rotors";
  const MixerMatrix M = mixer_matrix_eq55(*this);
  require_allocable(field, M);
  // Hover, u = [m g, 0, 0, 0], must need no negative squared rotor speed.
  const Eigen::VectorXd s_hover = mixer_inverse_eq54(M) * Vec4(mass_kg * gravity, 0.0, 0.0, 0.0);
  for (int i = 0; i < M.cols(); ++i)
    if (s_hover[i] < 0.0)
      throw InputError(fmt::format(
          "{}: hovering needs rotor {} at w^2 = {} rad^2/s^2 < 0: expected rotor positions "
          "around the centre of mass (the origin of B), so that hover needs no negative thrust",
          field, i + 1, format_value(s_hover[i])));
}

double VehicleParams::hover_rotor_speed() const {
  return std::sqrt(mass_kg * gravity / (static_cast<double>(rotor_count()) * thrust_coeff));
}

}  // namespace awquad::model
