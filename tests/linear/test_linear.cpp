// Linear models of the loop (linear/): every matrix against central finite differences of the
// nonlinear functions it linearises (model::rigid_body_derivative, the cascade's step), the
// nonlinear cascade against control::CascadedController itself, ZOH against a closed form.
#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <cmath>
#include <random>

#include "awquad/actuation/mixer.hpp"
#include "awquad/control/cascaded.hpp"
#include "awquad/linear/cascade_model.hpp"
#include "awquad/linear/loop_model.hpp"
#include "awquad/linear/plant_model.hpp"
#include "awquad/linear/state_space.hpp"
#include "awquad/math/error.hpp"

namespace {

using namespace awquad;
using namespace awquad::linear;

model::DragConfig some_drag() {
  model::DragConfig d;
  d.linear_N_s_m = Vec3(0.25, 0.3, 0.1);
  d.quadratic_N_s2_m2 = Vec3(0.02, 0.03, 0.05);
  return d;
}

double rel_err(const Eigen::MatrixXd& a, const Eigen::MatrixXd& b) {
  return (a - b).cwiseAbs().maxCoeff() / (1.0 + b.cwiseAbs().maxCoeff());
}

// Central differences of the plant derivative, column by column, with steps scaled per state.
void check_plant(const model::VehicleParams& vp, const Trim& trim) {
  const StateSpace s = linearise_plant(vp, trim);
  Eigen::MatrixXd A_fd(12, 12), B_fd(12, 4);
  for (int j = 0; j < 12; ++j) {
    Eigen::VectorXd e = Eigen::VectorXd::Zero(12);
    e[j] = 1e-5;
    A_fd.col(j) = (plant_deviation_derivative(vp, trim, e, Vec4::Zero()) -
                   plant_deviation_derivative(vp, trim, -e, Vec4::Zero())) /
                  2e-5;
  }
  for (int j = 0; j < 4; ++j) {
    Vec4 e = Vec4::Zero();
    e[j] = 10.0;
    B_fd.col(j) = (plant_deviation_derivative(vp, trim, Eigen::VectorXd::Zero(12), e) -
                   plant_deviation_derivative(vp, trim, Eigen::VectorXd::Zero(12), -e)) /
                  20.0;
  }
  EXPECT_LT(rel_err(s.A, A_fd), 1e-6) << "A =\n" << s.A << "\nFD =\n" << A_fd;
  for (int j = 0; j < 4; ++j)
    EXPECT_LT((s.B.col(j) - B_fd.col(j)).norm(), 1e-7 * (1.0 + s.B.col(j).norm())) << j;
  // At trim the nonlinear derivative vanishes (but the position's: p' = v0).
  const Eigen::VectorXd f0 =
      plant_deviation_derivative(vp, trim, Eigen::VectorXd::Zero(12), Vec4::Zero());
  EXPECT_LT(f0.tail(9).norm(), 1e-9);
  EXPECT_LT((f0.head(3) - trim.v_W).norm(), 1e-12);
}

TEST(LinearPlant, HoverMatchesFiniteDifferences) {
  const model::VehicleParams vp;
  check_plant(vp, trim_hover(vp));
}

TEST(LinearPlant, ForwardFlightWithDragMatchesFiniteDifferences) {
  const model::VehicleParams vp;
  const Trim t = trim_forward(vp, some_drag(), 6.0);
  EXPECT_GT(std::abs(vector_from_rotation(t.R_WB).y()), 0.05);  // pitched into the drag
  EXPECT_TRUE(t.inside_rotor_box);
  check_plant(vp, t);
}

TEST(LinearPlant, AVehicleWithOtherThanFourRotorsIsRefused) {
  model::VehicleParams hexa;
  for (int i = 0; i < 6; ++i) {
    const double a = M_PI / 6.0 + i * M_PI / 3.0;
    hexa.rotors.push_back({Vec3(0.2 * std::cos(a), 0.2 * std::sin(a), 0.0), i % 2 ? -1 : 1});
  }
  try {
    (void)trim_hover(hexa);
    ADD_FAILURE() << "accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("this vehicle has 6"), std::string::npos) << e.what();
  }
}

TEST(LinearPlant, HoverIsNotExponentiallyStable) {
  const model::VehicleParams vp;
  const StateSpace s = linearise_plant(vp, trim_hover(vp));
  EXPECT_EQ(stability_measure(s), 0.0);  // a chain of integrators: every eigenvalue 0
  EXPECT_TRUE((s.A.eigenvalues().array().abs() == 0.0).all());
}

TEST(LinearPlant, TrimErrors) {
  const model::VehicleParams vp;
  EXPECT_THROW(trim_forward(vp, std::nullopt, -1.0), InputError);
  EXPECT_THROW(trim_forward(vp, std::nullopt, std::nan("")), InputError);
  model::VehicleParams heavy = vp;
  heavy.mass_kg = 13.0;  // m g > 4 k w_max^2
  const Trim t = trim_hover(heavy);
  EXPECT_FALSE(t.inside_rotor_box);
  EXPECT_THROW(cascade_loop(heavy, CascadeGains::defaults(), t, 1e-3), InputError);
}

TEST(StateSpace, ZohOfDoubleIntegrator) {
  StateSpace c;
  c.A = Eigen::MatrixXd::Zero(2, 2);
  c.A(0, 1) = 1.0;
  c.B = Eigen::MatrixXd::Zero(2, 1);
  c.B(1, 0) = 1.0;
  const double h = 0.1;
  const StateSpace d = discretise_zoh(c, h);
  Eigen::MatrixXd A(2, 2), B(2, 1);
  A << 1.0, h, 0.0, 1.0;
  B << h * h / 2.0, h;
  EXPECT_LT((d.A - A).norm(), 1e-15);
  EXPECT_LT((d.B - B).norm(), 1e-15);
  EXPECT_THROW(discretise_zoh(d, h), InputError);
  EXPECT_THROW(discretise_zoh(c, 0.0), InputError);
}

// The linear cascade against central differences of cascade_step_nonlinear (output and the
// state update), in all 12 + 9 directions.
void check_cascade(const model::VehicleParams& vp, const Trim& trim) {
  const CascadeGains g = CascadeGains::defaults();
  const double dt = 1e-3;
  const CascadeLinear c = linearise_cascade(vp, g, trim, dt);
  const actuation::Mixer mixer(vp);
  auto eval = [&](const Eigen::VectorXd& dx, const Eigen::VectorXd& dxc, Eigen::VectorXd& ds,
                  Eigen::VectorXd& next) {
    CascadeState st;
    st.vel_i_W = c.vel_i_trim_W + dxc.segment<3>(kIv);
    st.rate_i_B = dxc.segment<3>(kIr);
    st.e_rate_last_B = dxc.segment<3>(kElast);
    st.have_last = true;
    const Vec4 u =
        cascade_step_nonlinear(vp, g, dt, false, st, state_from_deviation(trim, dx), trim.v_W);
    ds = mixer.M_inv() * u - trim.s_rad2_s2;
    next.resize(9);
    next << st.vel_i_W - c.vel_i_trim_W, st.rate_i_B, st.e_rate_last_B;
  };
  Eigen::VectorXd ds0, n0;
  eval(Eigen::VectorXd::Zero(12), Eigen::VectorXd::Zero(9), ds0, n0);
  EXPECT_LT(ds0.norm(), 1e-6 * trim.s_rad2_s2.norm());  // the trim holds the trim
  EXPECT_LT(n0.norm(), 1e-12);
  Eigen::MatrixXd Dc(4, 12), Cc(4, 9), Bc(9, 12), Ac(9, 9);
  const double h = 1e-6;
  for (int j = 0; j < 21; ++j) {
    Eigen::VectorXd dx = Eigen::VectorXd::Zero(12), dxc = Eigen::VectorXd::Zero(9);
    (j < 12 ? dx[j] : dxc[j - 12]) = h;
    Eigen::VectorXd dsp, np, dsm, nm;
    eval(dx, dxc, dsp, np);
    eval(-dx, -dxc, dsm, nm);
    const Eigen::VectorXd dds = (dsp - dsm) / (2 * h), dn = (np - nm) / (2 * h);
    if (j < 12) {
      Dc.col(j) = dds;
      Bc.col(j) = dn;
    } else {
      Cc.col(j - 12) = dds;
      Ac.col(j - 12) = dn;
    }
  }
  EXPECT_LT(rel_err(c.Dc, Dc), 1e-6) << "Dc\n" << c.Dc << "\nFD\n" << Dc;
  EXPECT_LT(rel_err(c.Cc, Cc), 1e-6) << "Cc\n" << c.Cc << "\nFD\n" << Cc;
  EXPECT_LT(rel_err(c.Bc, Bc), 1e-6) << "Bc\n" << c.Bc << "\nFD\n" << Bc;
  EXPECT_LT(rel_err(c.Ac, Ac), 1e-6) << "Ac\n" << c.Ac << "\nFD\n" << Ac;
}

TEST(LinearCascade, HoverMatchesFiniteDifferences) {
  const model::VehicleParams vp;
  check_cascade(vp, trim_hover(vp));
}

TEST(LinearCascade, ForwardFlightMatchesFiniteDifferences) {
  const model::VehicleParams vp;
  check_cascade(vp, trim_forward(vp, some_drag(), 6.0));
}

// cascade_step_nonlinear is the controller that flies: the same commands as
// control::CascadedController (scheme none, saturating rotors) on a random state sequence.
TEST(LinearCascade, NonlinearStepIsTheCascadedController) {
  const model::VehicleParams vp;
  const actuation::Mixer mixer(vp);
  const double dt = 1e-3;
  control::ControllerContext ctx{vp, mixer, dt, true, false, true, control::AntiWindup::None};
  const PartParams p =
      PartParams::resolve(control::cascaded_schema(), {}, "controller.params", "cascaded");
  control::CascadedController ctl(ctx, control::ControllerConfig{}, p);
  const CascadeGains g = CascadeGains::from_params(p);
  const Trim trim = trim_hover(vp);
  ctl.reset(state_from_deviation(trim, Eigen::VectorXd::Zero(12)));
  CascadeState st;
  std::mt19937_64 rng(7);
  std::normal_distribution<double> n01;  // only the inputs, not an oracle
  for (int k = 0; k < 50; ++k) {
    Eigen::VectorXd dx(12);
    for (int i = 0; i < 12; ++i) dx[i] = 0.05 * n01(rng);
    control::ControlInput in;
    in.t_s = k * dt;
    in.x = state_from_deviation(trim, dx);
    in.vel_c_W = Vec3(0.3, -0.2, 0.1);
    const control::ControlOutput out = control::step(ctl, in);
    const Vec4 u = cascade_step_nonlinear(vp, g, dt, true, st, in.x, in.vel_c_W);
    EXPECT_LT((out.u_cmd - u).cwiseAbs().maxCoeff(), 1e-12 * (1.0 + u.norm())) << k;
    ctl.commit(mixer.apply(out.u_cmd, true));
    EXPECT_LT((ctl.state().vel_i_W - st.vel_i_W).norm(), 1e-13) << k;
    EXPECT_LT((ctl.state().rate_i_B - st.rate_i_B).norm(), 1e-12) << k;
  }
}

TEST(LoopModel, UnsaturatedLoopIsStableAndMatchesTheNonlinearLoop) {
  const model::VehicleParams vp;
  for (const Trim& trim : {trim_hover(vp), trim_forward(vp, some_drag(), 6.0)}) {
    const LoopModel L = cascade_loop(vp, CascadeGains::defaults(), trim, 1e-3);
    const Eigen::VectorXcd ev = L.A.eigenvalues();
    EXPECT_LT(ev.cwiseAbs().maxCoeff(), 1.0);
    EXPECT_GT(ev.cwiseAbs().maxCoeff(), 0.999);  // the slow velocity loop at 1 kHz
    // A small deviation: linear and nonlinear loops agree to second order.
    Eigen::VectorXd x0 = Eigen::VectorXd::Zero(kLoopStates);
    x0[0] = 1e-3;
    x0[4] = 2e-4;
    x0[11] = 1e-3;
    const Eigen::MatrixXd P = Eigen::MatrixXd::Identity(kLoopStates, kLoopStates);
    const LoopRun lin = simulate_linear_loop(L, {}, P, x0, 500);
    const LoopRun non = simulate_nonlinear_loop(L, {}, P, x0, 500);
    EXPECT_FALSE(lin.saturated);
    EXPECT_FALSE(non.saturated);
    EXPECT_NEAR(non.final_level, lin.final_level, 1e-3 * lin.final_level);
  }
}

TEST(LoopModel, SamplesLieInTheEllipsoid) {
  Eigen::MatrixXd P(3, 3);
  P << 4, 1, 0, 1, 3, 0.5, 0, 0.5, 2;
  for (std::uint64_t s = 0; s < 200; ++s) {
    const Eigen::VectorXd x = sample_in_ellipsoid(P, 0.7, s);
    EXPECT_LE(x.dot(P * x), 0.7 * (1 + 1e-12));
  }
}

}  // namespace
