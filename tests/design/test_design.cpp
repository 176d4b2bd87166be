// Tests of awquad::design: the LMI layer and its SDPA backend, the paper's design LMIs (21)/(40),
// the margin check, and the online conditions of Remarks 1-2 (closed form vs SDP).
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <Eigen/Eigenvalues>
#include <cmath>
#include <cstdio>
#include <limits>
#include <random>

#include "awquad/design/lmi.hpp"
#include "awquad/design/paper_lmis.hpp"
#include "awquad/design/sector.hpp"
#include "awquad/math/error.hpp"
#include "awquad/math/saturation.hpp"

namespace {

using awquad::InputError;
using namespace awquad::design;
using Status = LmiResult::Status;

constexpr double kMass = 1.01;          // paper, Section IV
constexpr double kPaperKomega = 0.9605;  // paper's K_omega_i
constexpr double kPaperKz = 0.9019;      // paper's K_omega (z)

Eigen::MatrixXd scalar(double v) { return Eigen::MatrixXd::Constant(1, 1, v); }

double max_eig(const Eigen::MatrixXd& m) {
  return Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(m, Eigen::EigenvaluesOnly)
      .eigenvalues()
      .maxCoeff();
}

// ---------------------------------------------------------------------------------------------
// LMI layer: validation and the classification logic, without a solver

TEST(LmiProblem, RejectsBadInput) {
  LmiProblem p;
  const VarId x = p.add_variable("x", 0.0, 1.0);
  EXPECT_THROW(p.add_variable("x"), InputError);                // duplicate name
  EXPECT_THROW(p.add_variable(""), InputError);                 // empty name
  EXPECT_THROW(p.add_variable("y", 2.0, 1.0), InputError);      // lower > upper
  Eigen::MatrixXd asym(2, 2);
  asym << 0, 1, 2, 0;
  EXPECT_THROW(p.add_lmi("a", asym), InputError);               // not symmetric
  EXPECT_THROW(p.add_lmi("b", Eigen::MatrixXd(2, 3)), InputError);  // not square
  EXPECT_THROW(p.add_lmi("c", scalar(0.0), -1.0), InputError);  // negative margin
  const LmiId l = p.add_lmi("d", Eigen::MatrixXd::Identity(2, 2));
  EXPECT_THROW(p.add_term(l, x, scalar(1.0)), InputError);      // size mismatch
  EXPECT_THROW(p.add_term(l, VarId{7}, Eigen::MatrixXd::Identity(2, 2)), InputError);
  EXPECT_THROW(p.fix_variable(x, std::nan("")), InputError);
  EXPECT_THROW(p.set_objective(x, std::numeric_limits<double>::infinity()), InputError);
}

TEST(LmiProblem, FreeVariableInNothingIsRejectedBySdpa) {
  LmiProblem p;
  const VarId x = p.add_variable("x", 0.0, 1.0);
  p.add_variable("unused");
  const LmiId l = p.add_lmi("l", scalar(-1.0));
  p.add_term(l, x, scalar(1.0));
  EXPECT_THROW(SdpaBackend{}.solve(p), InputError);
}

// F(x) = x - 1 <= 0 with 0 <= x: classification of hand-given points.
LmiProblem one_dim() {
  LmiProblem p;
  const VarId x = p.add_variable("x", 0.0);
  const LmiId l = p.add_lmi("x<=1", scalar(-1.0));
  p.add_term(l, x, scalar(1.0));
  return p;
}

SolverOutput at(double x, SolverClaim claim) {
  SolverOutput o;
  o.x = Eigen::VectorXd::Constant(1, x);
  o.claim = claim;
  o.phase = "test";
  return o;
}

TEST(AssessSolution, ClassifiesByEigenvaluesNotByTheSolversWord) {
  const LmiProblem p = one_dim();
  EXPECT_EQ(assess_solution(p, at(0.5, SolverClaim::Unknown)).status, Status::Feasible);
  // On the boundary x = 1 (and just outside, within tol.feasible).
  EXPECT_EQ(assess_solution(p, at(1.0, SolverClaim::Optimal)).status, Status::MarginallyFeasible);
  EXPECT_EQ(assess_solution(p, at(1.0 + 5e-7, SolverClaim::Optimal)).status,
            Status::MarginallyFeasible);
  // Also the bound x >= 0 counts as a constraint.
  EXPECT_EQ(assess_solution(p, at(0.0, SolverClaim::Optimal)).status, Status::MarginallyFeasible);
  // The solver claims a point the check rejects: failure, not feasible.
  EXPECT_EQ(assess_solution(p, at(1.1, SolverClaim::Optimal)).status, Status::SolverFailure);
  // Infeasibility certificate from the solver, or a clearly infeasible point with no claim.
  EXPECT_EQ(assess_solution(p, at(1.1, SolverClaim::PrimalInfeasible)).status,
            Status::Infeasible);
  EXPECT_EQ(assess_solution(p, at(1.1, SolverClaim::Unknown)).status, Status::Infeasible);
  // Near-boundary violation without a conclusion: undecided.
  EXPECT_EQ(assess_solution(p, at(1.0 + 1e-5, SolverClaim::Unknown)).status,
            Status::SolverFailure);
  const LmiResult r = assess_solution(p, at(0.25, SolverClaim::Optimal));
  EXPECT_DOUBLE_EQ(r.value("x"), 0.25);
  EXPECT_NEAR(r.lmi("x<=1").max_eigenvalue, -0.75, 1e-15);
  EXPECT_THROW(r.value("nope"), InputError);
  EXPECT_FALSE(r.message.empty());
}

TEST(AssessSolution, MarginShiftsTheRequirement) {
  LmiProblem p;
  const VarId x = p.add_variable("x");
  const LmiId l = p.add_lmi("x<=1-0.5", scalar(-1.0), 0.5);  // x - 1 <= -0.5
  p.add_term(l, x, scalar(1.0));
  EXPECT_EQ(assess_solution(p, at(0.25, SolverClaim::Optimal)).status, Status::Feasible);
  EXPECT_EQ(assess_solution(p, at(0.5, SolverClaim::Optimal)).status,
            Status::MarginallyFeasible);
  EXPECT_EQ(assess_solution(p, at(0.75, SolverClaim::Unknown)).status, Status::Infeasible);
}

// ---------------------------------------------------------------------------------------------
// SDPA on textbook problems with known answers

// Solution of A^T P + P A = -Q by the Kronecker form (I (x) A^T + A^T (x) I) vec(P) = -vec(Q).
Eigen::Matrix2d lyapunov(const Eigen::Matrix2d& A, const Eigen::Matrix2d& Q) {
  Eigen::Matrix4d K = Eigen::Matrix4d::Zero();
  const Eigen::Matrix2d I = Eigen::Matrix2d::Identity();
  for (int i = 0; i < 2; ++i)
    for (int j = 0; j < 2; ++j) {
      K.block<2, 2>(2 * i, 2 * j) += I(i, j) * A.transpose();
      K.block<2, 2>(2 * i, 2 * j) += A.transpose()(i, j) * I;
    }
  const Eigen::Vector4d q = Eigen::Map<const Eigen::Vector4d>(Q.data());
  const Eigen::Vector4d p = K.partialPivLu().solve(-q);
  return Eigen::Map<const Eigen::Matrix2d>(p.data());
}

// minimise trace P s.t. A^T P + P A <= -I, P >= I, P = [p11 p12; p12 p22].
LmiProblem lyapunov_problem(const Eigen::Matrix2d& A, bool with_objective) {
  LmiProblem p;
  const VarId p11 = p.add_variable("p11");
  const VarId p12 = p.add_variable("p12");
  const VarId p22 = p.add_variable("p22");
  const Eigen::Matrix2d E11 = (Eigen::Matrix2d() << 1, 0, 0, 0).finished();
  const Eigen::Matrix2d E12 = (Eigen::Matrix2d() << 0, 1, 1, 0).finished();
  const Eigen::Matrix2d E22 = (Eigen::Matrix2d() << 0, 0, 0, 1).finished();
  const LmiId lyap = p.add_lmi("lyapunov", Eigen::MatrixXd::Zero(2, 2), 1.0);  // <= -1 I
  const LmiId pos = p.add_lmi("P>=I", Eigen::MatrixXd::Identity(2, 2));       // I - P <= 0
  const std::pair<VarId, Eigen::Matrix2d> basis[] = {{p11, E11}, {p12, E12}, {p22, E22}};
  for (const auto& [v, E] : basis) {
    p.add_term(lyap, v, A.transpose() * E + E * A);
    p.add_term(pos, v, -E);
  }
  if (with_objective) {
    p.set_objective(p11, 1.0);
    p.set_objective(p22, 1.0);
  }
  return p;
}

TEST(Sdpa, LyapunovMinimumTraceMatchesTheLyapunovEquation) {
  Eigen::Matrix2d A;
  A << 0.0, 1.0, -2.0, -0.3;  // stable: s^2 + 0.3 s + 2
  const Eigen::Matrix2d PL = lyapunov(A, Eigen::Matrix2d::Identity());
  // Precondition of the known answer: P_L >= I, so min trace P over {A^T P + P A <= -I, P >= I}
  // is attained at P_L (every feasible P satisfies P - P_L >= 0).
  ASSERT_LE(max_eig(Eigen::Matrix2d::Identity() - PL), 0.0);
  EXPECT_NEAR(PL(0, 0), 5.075, 1e-12);  // by hand
  EXPECT_NEAR(PL(0, 1), 0.25, 1e-12);
  EXPECT_NEAR(PL(1, 1), 2.5, 1e-12);

  const LmiProblem prob = lyapunov_problem(A, true);
  const LmiResult r = SdpaBackend{}.solve(prob);
  ASSERT_TRUE(r.found_point()) << r.message;
  EXPECT_EQ(r.status, Status::MarginallyFeasible) << r.message;  // optimum on the boundary
  EXPECT_EQ(r.claim, SolverClaim::Optimal) << r.solver_phase;
  EXPECT_EQ(r.solver_phase, "pdOPT");
  EXPECT_GT(r.iterations, 0);
  EXPECT_NEAR(r.value("p11"), PL(0, 0), 1e-5);
  EXPECT_NEAR(r.value("p12"), PL(0, 1), 1e-5);
  EXPECT_NEAR(r.value("p22"), PL(1, 1), 1e-5);
  EXPECT_NEAR(r.objective, PL.trace(), 1e-5);
  EXPECT_NEAR(r.primal_objective, PL.trace(), 1e-5);
  EXPECT_NEAR(r.dual_objective, PL.trace(), 1e-5);

  // The certificate, recomputed here from the returned P.
  Eigen::Matrix2d P;
  P << r.value("p11"), r.value("p12"), r.value("p12"), r.value("p22");
  const double lyap_max = max_eig(A.transpose() * P + P * A);
  EXPECT_LE(lyap_max, -1.0 + 1e-6);
  EXPECT_NEAR(lyap_max, -1.0, 1e-5);  // active at the optimum
  EXPECT_GE(-max_eig(-P), 1.0 - 1e-6);
  EXPECT_NEAR(r.lmi("lyapunov").max_eigenvalue, lyap_max, 1e-12);
  EXPECT_LE(r.lmi("lyapunov").violation(), 1e-6);
  EXPECT_LE(r.lmi("P>=I").violation(), 1e-6);
}

TEST(Sdpa, StrictFeasibilityIsReportedFeasible) {
  Eigen::Matrix2d A;
  A << 0.0, 1.0, -2.0, -0.3;
  const LmiResult r = SdpaBackend{}.solve(lyapunov_problem(A, false));
  EXPECT_EQ(r.status, Status::Feasible) << r.message;
  EXPECT_LT(r.worst_violation, -1e-6);
}

TEST(Sdpa, UnstableSystemHasNoLyapunovMatrix) {
  Eigen::Matrix2d A;
  A << 0.2, 1.0, -2.0, 0.1;  // trace 0.3 > 0: eigenvalues with positive real part
  const LmiResult r = SdpaBackend{}.solve(lyapunov_problem(A, true));
  EXPECT_EQ(r.status, Status::Infeasible) << r.message;
  EXPECT_GT(r.worst_violation, 1e-4);
}

TEST(Sdpa, FixedVariablesAreSubstituted) {
  // minimise x + y s.t. x + y >= 1 (as 1 - x - y <= 0), x fixed to 0.7, y >= 0.
  LmiProblem p;
  const VarId x = p.add_variable("x");
  const VarId y = p.add_variable("y", 0.0);
  const LmiId l = p.add_lmi("sum>=1", scalar(1.0));
  p.add_term(l, x, scalar(-1.0));
  p.add_term(l, y, scalar(-1.0));
  p.fix_variable(x, 0.7);
  p.set_objective(x, 1.0);
  p.set_objective(y, 1.0);
  const LmiResult r = SdpaBackend{}.solve(p);
  ASSERT_TRUE(r.found_point()) << r.message;
  EXPECT_DOUBLE_EQ(r.value("x"), 0.7);
  EXPECT_NEAR(r.value("y"), 0.3, 1e-6);

  // Everything fixed: only checked, not solved.
  p.fix_variable(y, 0.1);
  const LmiResult r2 = SdpaBackend{}.solve(p);
  EXPECT_EQ(r2.claim, SolverClaim::NotRun);
  EXPECT_EQ(r2.status, Status::Infeasible) << r2.message;
}

// ---------------------------------------------------------------------------------------------
// Paper matrices: (19) -> (20) -> (21) and (38) -> (39) -> (40), and the determinants

TEST(PaperMatrices, CongruencesAndDeterminants) {
  std::mt19937 rng(21);
  std::uniform_real_distribution<double> u(0.05, 5.0);
  for (int n = 0; n < 50; ++n) {
    const double K = u(rng), Ka = u(rng), W = u(rng), m = u(rng);
    const Eigen::Matrix2d D = Eigen::Vector2d(1.0, 1.0 / W).asDiagonal();
    const Eigen::Matrix2d M20 = D * upsilon_eq19(K, Ka, W) * D;
    EXPECT_TRUE(M20.isApprox(lmi_eq20(K, Ka, W), 1e-12));
    EXPECT_TRUE(lmi_eq20(K, Ka, W).isApprox(lmi21_matrix(K, Ka / W, 1.0 / W), 1e-12));
    const Eigen::Matrix2d M39 = D * pi_eq38(m, K, Ka, W) * D;
    EXPECT_TRUE(M39.isApprox(lmi_eq39(m, K, Ka, W), 1e-12));
    EXPECT_TRUE(lmi_eq39(m, K, Ka, W).isApprox(lmi40_matrix(m, K, Ka / W, 1.0 / W), 1e-12));

    const double Y = u(rng), V = u(rng);
    EXPECT_NEAR(lmi21_matrix(K, Y, V).determinant(), lmi21_determinant(K, Y, V), 1e-10);
    EXPECT_NEAR(lmi40_matrix(m, K, Y, V).determinant(), lmi40_determinant(m, K, Y, V), 1e-10);
    EXPECT_LE(lmi21_determinant(K, Y, V), 0.0);
    // One eigenvalue is always >= 0: no strictly feasible point anywhere.
    EXPECT_GE(max_eig(lmi21_matrix(K, Y, V)), -1e-12);
    EXPECT_GE(max_eig(lmi40_matrix(m, K, Y, V)), -1e-12);
  }
  // On the face, with any split of K into Y + V, the LMI holds (K_a is not pinned).
  for (double ka : {0.1, 1.0, 7.0}) {
    const double V = kPaperKomega / (1.0 + ka), Y = ka * V;
    EXPECT_NEAR(max_eig(lmi21_matrix(kPaperKomega, Y, V)), 0.0, 1e-14);
    const double Vh = kMass * kMass * kPaperKz / (1.0 + ka), Yh = ka * Vh;
    EXPECT_NEAR(max_eig(lmi40_matrix(kMass, kPaperKz, Yh, Vh)), 0.0, 1e-14);
  }
}

TEST(PaperLmis, AnyAwcGainOnTheFaceIsAdmissibleAndOffTheFaceIsNot) {
  for (double ka : {0.2, 1.0, 5.0}) {
    PaperLmiOptions o;
    o.fixed_K_omega = kPaperKomega;
    LmiProblem p = lmi21_attitude(o);
    const double V = kPaperKomega / (1.0 + ka);
    p.fix_variable(*p.find_variable("Y"), ka * V);
    p.fix_variable(*p.find_variable("V"), V);
    EXPECT_EQ(SdpaBackend{}.solve(p).status, Status::MarginallyFeasible);
  }
  PaperLmiOptions o;
  o.fixed_K_omega = kPaperKomega;
  LmiProblem p = lmi21_attitude(o);
  p.fix_variable(*p.find_variable("Y"), 0.5);
  p.fix_variable(*p.find_variable("V"), 0.5 + 0.05);  // 0.09 off the face
  EXPECT_EQ(SdpaBackend{}.solve(p).status, Status::Infeasible);
}

// ---------------------------------------------------------------------------------------------
// The design: (21) and (40) through SDPA

// Prints the numbers docs/design.md quotes (run with --gtest_filter='DesignGains.*:MarginCheck.*').
void print_design(const char* title, const GainDesignReport& rep) {
  std::printf("[ design   ] %s\n", title);
  const LmiDesign* ds[] = {&rep.attitude, &rep.thrust};
  const char* names[] = {"(21)", "(40)"};
  for (int i = 0; i < 2; ++i) {
    const LmiDesign& d = *ds[i];
    std::printf(
        "[ design   ]   %s %s, SDPA %s after %d iterations: K_omega = %.10g, Y = %.10g, "
        "V = %.10g, K_a = Y/V = %.10g, W = 1/V = %.10g, eigenvalues (%.4g, %.4g), face residual "
        "%.3g, det %.3g\n",
        names[i], to_string(d.result.status), d.result.solver_phase.c_str(), d.result.iterations,
        d.K_omega, d.Y, d.V, d.K_a, d.W, d.eigenvalues(0), d.eigenvalues(1), d.face_residual,
        d.determinant);
  }
}

void expect_on_face(const LmiDesign& d, double mass, bool thrust) {
  SCOPED_TRACE(d.result.message);
  EXPECT_EQ(d.result.status, Status::MarginallyFeasible);
  // Y + V = K_omega (resp. m^2 K_omega) to solver tolerance.
  EXPECT_LE(std::abs(d.face_residual), 1e-6 * std::max(1.0, d.K_omega));
  const double expected_residual = thrust ? face40_residual(mass, d.K_omega, d.Y, d.V)
                                          : face21_residual(d.K_omega, d.Y, d.V);
  EXPECT_DOUBLE_EQ(d.face_residual, expected_residual);
  // Largest eigenvalue: zero up to solver tolerance; the other is -2K resp. -(1 + m^2) K.
  EXPECT_LE(d.eigenvalues(1), 1e-9);
  EXPECT_GE(d.eigenvalues(1), -1e-6);
  const double other = thrust ? -(1.0 + mass * mass) * d.K_omega : -2.0 * d.K_omega;
  EXPECT_NEAR(d.eigenvalues(0), other, 1e-5 * std::max(1.0, d.K_omega));
  EXPECT_NEAR(d.result.lmis.at(0).max_eigenvalue, d.eigenvalues(1), 1e-12);
  EXPECT_LE(d.determinant, 0.0);
  EXPECT_GE(d.determinant, -1e-12);
  // Y = V by symmetry: K_a = 1; W = 1/V = (1 + K_a)/K_omega (resp. /(m^2 K_omega)).
  EXPECT_NEAR(d.K_a, 1.0, 1e-6);
  EXPECT_DOUBLE_EQ(d.W, 1.0 / d.V);
  const double face_k = thrust ? mass * mass * d.K_omega : d.K_omega;
  EXPECT_NEAR(d.W, (1.0 + d.K_a) / face_k, 1e-5 * d.W);
}

TEST(DesignGains, PaperVehicleFreeKomegaLiesOnTheFace) {
  const GainDesignReport rep = design_gains(GainDesignRequest{});
  print_design("K_omega free, 1e-3 <= K_omega, Y, V <= 10, no objective", rep);
  ASSERT_EQ(rep.status, GainDesignReport::Status::Designed) << rep.message;
  expect_on_face(rep.attitude, kMass, false);
  expect_on_face(rep.thrust, kMass, true);
  for (std::size_t i = 0; i < 3; ++i) {
    EXPECT_EQ(rep.K_omega_i[i], rep.attitude.K_omega);
    EXPECT_EQ(rep.K_a_i[i], rep.attitude.K_a);
  }
  EXPECT_EQ(rep.K_omega_z, rep.thrust.K_omega);
  EXPECT_EQ(rep.K_abar, rep.thrust.K_a);
  // K_omega is free: inside the bounds, wherever the solver stops.
  EXPECT_GE(rep.attitude.K_omega, 1e-3);
  EXPECT_LE(rep.attitude.K_omega, 10.0);
  EXPECT_NE(rep.structure.find("no strictly feasible point"), std::string::npos);
  EXPECT_NE(rep.structure.find("not pin"), std::string::npos);
  EXPECT_NE(rep.structure.find("symmetry"), std::string::npos);
}

TEST(DesignGains, PaperGainsFixedGiveThePaperAwcGains) {
  GainDesignRequest req;
  req.attitude.fixed_K_omega = kPaperKomega;
  req.thrust.fixed_K_omega = kPaperKz;
  const GainDesignReport rep = design_gains(req);
  print_design("K_omega fixed to the paper's 0.9605 (21) and 0.9019 (40)", rep);
  ASSERT_EQ(rep.status, GainDesignReport::Status::Designed) << rep.message;
  expect_on_face(rep.attitude, kMass, false);
  expect_on_face(rep.thrust, kMass, true);
  EXPECT_EQ(rep.K_omega_i[0], kPaperKomega);
  EXPECT_EQ(rep.K_omega_z, kPaperKz);
  EXPECT_NEAR(rep.attitude.Y, kPaperKomega / 2.0, 1e-6);
  EXPECT_NEAR(rep.attitude.V, kPaperKomega / 2.0, 1e-6);
  EXPECT_NEAR(rep.thrust.Y, kMass * kMass * kPaperKz / 2.0, 1e-6);
  EXPECT_NEAR(rep.thrust.V, kMass * kMass * kPaperKz / 2.0, 1e-6);
  EXPECT_NEAR(rep.K_a_i[0], 1.0, 1e-6);  // the paper's K_a_i = 1
  EXPECT_NEAR(rep.K_abar, 1.0, 1e-6);    // the paper's K_abar = 1
  EXPECT_NEAR(rep.W_attitude, 2.0 / kPaperKomega, 1e-5);
  EXPECT_NEAR(rep.W_thrust, 2.0 / (kMass * kMass * kPaperKz), 1e-5);
}

TEST(DesignGains, ObjectivesMoveKomegaAlongTheFace) {
  PaperLmiOptions lo, hi;
  lo.objective = DesignObjective::MinimiseKomega;
  hi.objective = DesignObjective::MaximiseKomega;
  const SdpaBackend b(design_sdpa_options());
  const LmiResult rl = b.solve(lmi21_attitude(lo));
  const LmiResult rh = b.solve(lmi21_attitude(hi));
  std::printf("[ design   ] (21) minimise K_omega: %s %s, K_omega = %.10g, Y = %.10g, V = %.10g\n",
              to_string(rl.status), rl.solver_phase.c_str(), rl.value("K_omega"), rl.value("Y"),
              rl.value("V"));
  std::printf("[ design   ] (21) maximise K_omega: %s %s, K_omega = %.10g, Y = %.10g, V = %.10g\n",
              to_string(rh.status), rh.solver_phase.c_str(), rh.value("K_omega"), rh.value("Y"),
              rh.value("V"));
  ASSERT_TRUE(rl.found_point()) << rl.message;
  ASSERT_TRUE(rh.found_point()) << rh.message;
  // Minimum: Y = V = 1e-3 (their lower bounds), K = 2e-3. Maximum: K = 10 (its upper bound).
  EXPECT_NEAR(rl.value("K_omega"), 2e-3, 1e-5);
  EXPECT_NEAR(rh.value("K_omega"), 10.0, 1e-5);
  EXPECT_LE(rl.lmi("eq21").max_eigenvalue, 1e-9);
  EXPECT_LE(rh.lmi("eq21").max_eigenvalue, 1e-9);
}

TEST(DesignGains, RejectsBadRequests) {
  GainDesignRequest req;
  req.mass_kg = 0.0;
  EXPECT_THROW(design_gains(req), InputError);
  req = GainDesignRequest{};
  req.attitude.fixed_K_omega = -1.0;
  EXPECT_THROW(design_gains(req), InputError);
  req = GainDesignRequest{};
  req.thrust.Y.lower = 5.0;
  req.thrust.Y.upper = 1.0;
  EXPECT_THROW(design_gains(req), InputError);
  EXPECT_THROW(check_margin_infeasible(GainDesignRequest{}, 1e-9), InputError);
}

TEST(MarginCheck, AnyPositiveMarginIsInfeasible) {
  for (double eps : {1e-3, 1e-1}) {
    SCOPED_TRACE(eps);
    const MarginCheck mc = check_margin_infeasible(GainDesignRequest{}, eps);
    std::printf("[ design   ] %s\n", mc.message.c_str());
    EXPECT_EQ(mc.status, MarginCheck::Status::ConfirmedInfeasible) << mc.message;
    EXPECT_EQ(mc.attitude.status, Status::Infeasible) << mc.attitude.message;
    EXPECT_EQ(mc.thrust.status, Status::Infeasible) << mc.thrust.message;
    EXPECT_EQ(mc.attitude.claim, SolverClaim::PrimalInfeasible) << mc.attitude.solver_phase;
    // Best achievable margin is 0 (up to solver accuracy), never eps.
    EXPECT_NEAR(mc.best_margin_attitude, 0.0, 1e-6) << mc.best_margin_attitude_result.message;
    EXPECT_NEAR(mc.best_margin_thrust, 0.0, 1e-6) << mc.best_margin_thrust_result.message;
  }
  GainDesignRequest fixed;
  fixed.attitude.fixed_K_omega = kPaperKomega;
  fixed.thrust.fixed_K_omega = kPaperKz;
  const MarginCheck mc = check_margin_infeasible(fixed, 1e-3);
  EXPECT_EQ(mc.status, MarginCheck::Status::ConfirmedInfeasible) << mc.message;
}

// ---------------------------------------------------------------------------------------------
// Sector condition (16)/(34): Remarks 1-3 on hand-built cases

TEST(Sector, RemarkOneAndTwoCasesAndTheNormalSector) {
  // Normal case: lower_n < 0 < upper_n, saturated either way -> sector condition holds.
  EXPECT_EQ(classify_sector_command(3.0, -1.0, 1.0), Regime::Sector);
  EXPECT_EQ(classify_sector_command(-3.0, -1.0, 1.0), Regime::Sector);
  EXPECT_EQ(classify_sector_command(0.3, -1.0, 1.0), Regime::Unsaturated);
  // Remark 1, first case: tau_C + tau_A > taubar_n with taubar_n < 0.
  EXPECT_EQ(classify_sector_command(1.0, -2.0, -0.5), Regime::Remark);
  EXPECT_EQ(classify_sector_command(-0.4, -2.0, -0.5), Regime::Remark);  // still above -0.5
  // Remark 1, second case: tau_C + tau_A < tau_n with tau_n > 0.
  EXPECT_EQ(classify_sector_command(-1.0, 0.5, 2.0), Regime::Remark);
  EXPECT_EQ(classify_sector_command(0.2, 0.5, 2.0), Regime::Remark);
  // With the same shifted limits, saturation on the other side satisfies (16) again.
  EXPECT_EQ(classify_sector_command(-3.0, -2.0, -0.5), Regime::Sector);
  EXPECT_EQ(classify_sector_command(3.0, 0.5, 2.0), Regime::Sector);
  // Remark 2 (thrust, [T_lo - T_beta, T_hi - T_beta]): T_beta above T_hi, or below T_lo = 0.
  const double T_max = 11.83;
  EXPECT_EQ(classify_sector_command(0.2, 0.0 - 12.5, T_max - 12.5), Regime::Remark);
  EXPECT_EQ(classify_sector_command(-0.1, 0.0 - (-0.3), T_max - (-0.3)), Regime::Remark);
  EXPECT_EQ(classify_sector_command(5.0, 0.0 - 9.9, T_max - 9.9), Regime::Sector);

  // classify_sector on (achieved - beta, Dz) directly, built with the math library.
  const double u = 1.0, lo = -2.0, hi = -0.5;
  EXPECT_EQ(classify_sector(awquad::sat(u, lo, hi), awquad::deadzone(u, lo, hi)), Regime::Remark);
  EXPECT_EQ(classify_sector(0.8, 0.2), Regime::Sector);
  EXPECT_EQ(classify_sector(-0.8, -0.2), Regime::Sector);
  EXPECT_EQ(classify_sector(0.8, -0.2), Regime::Remark);
  EXPECT_EQ(classify_sector(0.0, 0.2), Regime::Remark);  // zero limit: (16) is strict
  EXPECT_EQ(classify_sector(0.3, 0.0), Regime::Unsaturated);
  EXPECT_EQ(static_cast<int>(Regime::Unsaturated), 0);
  EXPECT_EQ(static_cast<int>(Regime::Sector), 1);
  EXPECT_EQ(static_cast<int>(Regime::Remark), 2);
  EXPECT_THROW(classify_sector(std::nan(""), 1.0), InputError);
  EXPECT_THROW(classify_sector_command(0.0, 1.0, -1.0), InputError);
}

// ---------------------------------------------------------------------------------------------
// Online conditions: closed form

TEST(OnlineClosedForm, AttitudeHandCases) {
  const double K = kPaperKomega, Ka = 1.0;  // threshold |Dz|/|e| = K/(1+Ka) = 0.48025
  using S = OnlineCondition::Status;
  using C = OnlineCondition::Case;
  auto r = online_condition_attitude(1.0, -0.3, K, Ka);  // opposing, gain dominates
  EXPECT_EQ(r.status, S::Feasible);
  EXPECT_EQ(r.sign_case, C::Opposing);
  EXPECT_NEAR(r.slack, K * 1.0 - 2.0 * 0.3, 1e-15);
  EXPECT_NEAR(r.vdot, vdot_eq14(1.0, -0.3, K, Ka), 0.0);
  r = online_condition_attitude(1.0, -0.6, K, Ka);  // opposing, gain insufficient
  EXPECT_EQ(r.status, S::Infeasible);
  EXPECT_LT(r.relative_slack, 0.0);
  r = online_condition_attitude(-1.0, 0.6, K, Ka);  // same, mirrored
  EXPECT_EQ(r.status, S::Infeasible);
  r = online_condition_attitude(1.0, 5.0, K, Ka);  // aiding: always
  EXPECT_EQ(r.status, S::Feasible);
  EXPECT_EQ(r.sign_case, C::Aiding);
  r = online_condition_attitude(1.0, 0.0, K, Ka);
  EXPECT_EQ(r.sign_case, C::NoDeadzone);
  EXPECT_EQ(r.status, S::Feasible);
  // On the boundary K|e| = (1 + K_a)|Dz| the non-strict condition holds.
  r = online_condition_attitude(2.0, -K, K, Ka);
  EXPECT_EQ(r.status, S::Feasible);
  EXPECT_NEAR(r.relative_slack, 0.0, 1e-15);
  EXPECT_THROW(online_condition_attitude(1.0, 1.0, 0.0, 1.0), InputError);
  EXPECT_THROW(online_condition_attitude(1.0, 1.0, 1.0, -0.5), InputError);
}

TEST(OnlineClosedForm, ThrustHasTheSignReversed) {
  const double K = kPaperKz, Kab = 1.0, c = (1.0 + Kab) / kMass;  // threshold K/c = 0.4555
  using S = OnlineCondition::Status;
  using C = OnlineCondition::Case;
  auto r = online_condition_thrust(1.0, 0.3, K, Kab, kMass);  // e d > 0: opposing
  EXPECT_EQ(r.sign_case, C::Opposing);
  EXPECT_EQ(r.status, S::Feasible);
  EXPECT_NEAR(r.slack, K - c * 0.3, 1e-15);
  r = online_condition_thrust(1.0, 0.6, K, Kab, kMass);
  EXPECT_EQ(r.status, S::Infeasible);
  r = online_condition_thrust(1.0, -5.0, K, Kab, kMass);  // e d < 0: aiding
  EXPECT_EQ(r.sign_case, C::Aiding);
  EXPECT_EQ(r.status, S::Feasible);
  // The attitude rule would get these two wrong.
  EXPECT_EQ(online_condition_attitude(1.0, -5.0, K, Kab).status, S::Infeasible);
  EXPECT_NEAR(r.vdot, vdot_eq32(1.0, -5.0, K, Kab, kMass), 0.0);
  EXPECT_THROW(online_condition_thrust(1.0, 1.0, 1.0, 1.0, 0.0), InputError);
}

// ---------------------------------------------------------------------------------------------
// Online conditions: closed form vs the SDP (25)-(26) / (43)-(44), random samples

struct Sample {
  double e, dz, K, Ka, m;
};

Sample draw(std::mt19937& rng) {
  std::uniform_real_distribution<double> logmag(std::log(1e-2), std::log(3.0));
  std::uniform_real_distribution<double> gain(0.2, 3.0);
  std::uniform_real_distribution<double> mass(0.5, 2.0);
  std::bernoulli_distribution sign(0.5);
  auto mag = [&] { return (sign(rng) ? 1.0 : -1.0) * std::exp(logmag(rng)); };
  Sample s;
  s.e = mag();
  s.dz = mag();
  s.K = gain(rng);
  s.Ka = gain(rng);
  s.m = mass(rng);
  return s;
}

OnlineVerdict expected(const OnlineCondition& c) {
  return c.status == OnlineCondition::Status::Feasible ? OnlineVerdict::Feasible
                                                       : OnlineVerdict::Infeasible;
}

TEST(OnlineSdp, AgreesWithTheClosedFormOnRandomSamples) {
  std::mt19937 rng(20240601u);
  const SdpaBackend backend;
  constexpr int kSamples = 300;
  constexpr double kTieBand = 0.02;  // skip |relative slack| < 2 %: ties may go either way
  int checked = 0, feasible = 0, infeasible = 0, opposing_feasible = 0;
  for (int n = 0; n < kSamples; ++n) {
    const Sample s = draw(rng);
    const OnlineCondition ca = online_condition_attitude(s.e, s.dz, s.K, s.Ka);
    const OnlineCondition ct = online_condition_thrust(s.e, s.dz, s.K, s.Ka, s.m);
    for (const OnlineForm form : {OnlineForm::MatrixLmi, OnlineForm::InstantQuadratic}) {
      if (std::abs(ca.relative_slack) >= kTieBand) {
        const OnlineSdpResult r =
            online_condition_attitude_sdp(s.e, s.dz, s.K, s.Ka, backend, form);
        EXPECT_EQ(r.verdict, expected(ca))
            << "attitude e=" << s.e << " dz=" << s.dz << " K=" << s.K << " Ka=" << s.Ka
            << " form=" << static_cast<int>(form) << ": " << r.lmi.message;
        ++checked;
        (ca.status == OnlineCondition::Status::Feasible ? feasible : infeasible)++;
        if (ca.status == OnlineCondition::Status::Feasible &&
            ca.sign_case == OnlineCondition::Case::Opposing)
          ++opposing_feasible;
        // A feasible verdict comes with a point that satisfies (25)-(26) as printed.
        if (r.verdict == OnlineVerdict::Feasible && form == OnlineForm::MatrixLmi) {
          const double lb = r.lmi.value("lambda_bar"), W = r.lmi.value("W");
          EXPECT_LE(max_eig(lmi25_matrix(s.K, s.Ka, lb, W)), 1e-6);
          const double n2 = s.e * s.e + s.dz * s.dz;
          EXPECT_GE(condition26(s.e, s.dz, lb, W) / n2, -1e-6);
        }
      }
      if (std::abs(ct.relative_slack) >= kTieBand) {
        const OnlineSdpResult r =
            online_condition_thrust_sdp(s.e, s.dz, s.K, s.Ka, s.m, backend, form);
        EXPECT_EQ(r.verdict, expected(ct))
            << "thrust e=" << s.e << " d=" << s.dz << " K=" << s.K << " Kab=" << s.Ka
            << " m=" << s.m << " form=" << static_cast<int>(form) << ": " << r.lmi.message;
        ++checked;
        (ct.status == OnlineCondition::Status::Feasible ? feasible : infeasible)++;
        if (r.verdict == OnlineVerdict::Feasible && form == OnlineForm::MatrixLmi) {
          const double sb = r.lmi.value("sigma_bar"), W = r.lmi.value("W");
          EXPECT_LE(max_eig(lmi43_matrix(s.K, s.Ka, s.m, sb, W)), 1e-6);
          const double n2 = s.e * s.e + s.dz * s.dz;
          EXPECT_GE(condition44(s.e, s.dz, sb, W) / n2, -1e-6);
        }
      }
    }
  }
  std::printf("[ design   ] online conditions: %d SDP solves compared with the closed form "
              "(%d feasible, %d infeasible, %d feasible with opposing signs)\n",
              checked, feasible, infeasible, opposing_feasible);
  // The sample must exercise every branch, or the comparison proves little.
  EXPECT_GT(checked, 4 * kSamples * 9 / 10);
  EXPECT_GT(feasible, 100);
  EXPECT_GT(infeasible, 100);
  EXPECT_GT(opposing_feasible, 20);
}

// A solver that diverges (non-finite x, e.g. with K_omega fixed at 1e6 or a
// margin of 1e10) is a SolverFailure, not an abort in the eigenvalue check.
TEST(LmiLayer, ANonFinitePointIsASolverFailureNotAnAbort) {
  const LmiProblem p = lmi21_attitude();
  SolverOutput out;
  out.x = Eigen::VectorXd::Constant(3, std::numeric_limits<double>::quiet_NaN());
  out.claim = SolverClaim::Unknown;
  const LmiResult r = assess_solution(p, out, LmiTolerances{});
  EXPECT_EQ(r.status, Status::SolverFailure);
  EXPECT_NE(r.message.find("non-finite"), std::string::npos) << r.message;
  out.x = Eigen::Vector3d(1e308, 1e308, 1e308);  // finite, but F(x) overflows to inf
  EXPECT_EQ(assess_solution(p, out, LmiTolerances{}).status, Status::SolverFailure);
}

TEST(PaperLmis, AFixedKomegaOutsideItsBoundsOrAHugeMarginIsAnInputError) {
  GainDesignRequest req;
  req.thrust.fixed_K_omega = 1e6;
  EXPECT_THROW(req.validate(), InputError);
  req.thrust.fixed_K_omega = 0.9019;
  req.attitude.margin = 1e10;
  EXPECT_THROW(req.validate(), InputError);
  req.attitude.margin = 0.0;
  EXPECT_NO_THROW(req.validate());
}

}  // namespace
