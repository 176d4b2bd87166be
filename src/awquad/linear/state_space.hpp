#pragma once
/// @file State-space models x' = A x + B u (continuous) or x+ = A x + B u (discrete), and the
/// zero-order-hold discretisation.
#include <Eigen/Core>
#include <string>
#include <vector>

namespace awquad::linear {

/// A linear system with named states and inputs. dt_s = 0: continuous time (x' = A x + B u);
/// dt_s > 0: discrete time with that period (x_{k+1} = A x_k + B u_k).
struct StateSpace {
  Eigen::MatrixXd A;
  Eigen::MatrixXd B;
  double dt_s = 0.0;
  std::vector<std::string> states;  ///< one name per state (with its unit), e.g. "v_W.x [m/s]"
  std::vector<std::string> inputs;  ///< one name per input

  Eigen::Index state_count() const { return A.rows(); }
  Eigen::Index input_count() const { return B.cols(); }
  /// Asserts square A, matching B and name counts, dt_s >= 0.
  void check() const;
};

/// Exact zero-order-hold discretisation with period dt_s > 0: A_d = exp(A dt), B_d =
/// int_0^dt exp(A t) dt B, from the exponential of [[A, B], [0, 0]] dt. Throws InputError for
/// a discrete input or dt_s <= 0.
StateSpace discretise_zoh(const StateSpace& continuous, double dt_s);

/// Spectral radius (discrete) resp. largest real part (continuous) of A: < 1 resp. < 0 means
/// asymptotically stable.
double stability_measure(const StateSpace& sys);

}  // namespace awquad::linear
