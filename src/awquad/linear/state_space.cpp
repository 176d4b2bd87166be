#include "awquad/linear/state_space.hpp"

#include <fmt/format.h>

#include <Eigen/Eigenvalues>
#include <unsupported/Eigen/MatrixFunctions>

#include "awquad/math/assert.hpp"
#include "awquad/math/error.hpp"

namespace awquad::linear {

void StateSpace::check() const {
  AWQUAD_ASSERT(A.rows() == A.cols(), "StateSpace: A is not square");
  AWQUAD_ASSERT(B.rows() == A.rows(), "StateSpace: B has the wrong number of rows");
  AWQUAD_ASSERT(states.empty() || static_cast<Eigen::Index>(states.size()) == A.rows(),
                "StateSpace: one name per state");
  AWQUAD_ASSERT(inputs.empty() || static_cast<Eigen::Index>(inputs.size()) == B.cols(),
                "StateSpace: one name per input");
  AWQUAD_ASSERT(dt_s >= 0.0, "StateSpace: dt_s >= 0");
}

StateSpace discretise_zoh(const StateSpace& c, double dt_s) {
  c.check();
  if (c.dt_s != 0.0)
    throw InputError(fmt::format("discretise_zoh: the system is already discrete (dt = {} s)",
                                 format_value(c.dt_s)));
  require_greater("discretise_zoh dt", dt_s, 0.0);
  const Eigen::Index n = c.A.rows(), m = c.B.cols();
  Eigen::MatrixXd big = Eigen::MatrixXd::Zero(n + m, n + m);
  big.topLeftCorner(n, n) = c.A * dt_s;
  big.topRightCorner(n, m) = c.B * dt_s;
  const Eigen::MatrixXd e = big.exp();
  StateSpace d = c;
  d.A = e.topLeftCorner(n, n);
  d.B = e.topRightCorner(n, m);
  d.dt_s = dt_s;
  return d;
}

double stability_measure(const StateSpace& sys) {
  sys.check();
  const Eigen::VectorXcd ev = sys.A.eigenvalues();
  double m = sys.dt_s > 0.0 ? 0.0 : -std::numeric_limits<double>::infinity();
  for (Eigen::Index i = 0; i < ev.size(); ++i)
    m = std::max(m, sys.dt_s > 0.0 ? std::abs(ev[i]) : ev[i].real());
  return m;
}

}  // namespace awquad::linear
