/// @file SdpaBackend: the only translation unit that includes SDPA's headers.
///
/// SDPA's callable library solves (in its user convention, the one of getResultXVec)
///     minimise  sum_k c_k y_k   s.t.  X = sum_k F_k y_k - F_0 >= 0  (PSD).
/// An LMI F_j(x) = G_0 + sum_i x_i G_i <= -eps I is  -G_0 - eps I - sum_i x_i G_i >= 0, so
/// SDPA's F_0 = G_0 + eps I (+ fixed terms) and F_k = -G_k. Bounds lo <= x_i <= hi become the
/// diagonal (LP) entries x_i - lo >= 0 (F_k = +1, F_0 = lo) and hi - x_i >= 0 (F_k = -1, F_0 = -hi).
///
/// The phase reported is SDPA's getPhaseString(), whose "p" is the problem above (our LMIs):
/// "dUNBD" / "pdINF" / "pINF_dFEAS" mean the LMIs are infeasible (see claim_of_phase()).
#include <fmt/format.h>
#include <sdpa_call.h>

#include <dlfcn.h>

#include <Eigen/Eigenvalues>
#include <cstdio>
#include <cstring>
#include <iostream>
#include <mutex>
#include <optional>
#include <streambuf>
#include <string>
#include <utility>
#include <vector>

#include "awquad/design/lmi.hpp"
#include "awquad/math/assert.hpp"
#include "awquad/math/error.hpp"

namespace awquad::design {

namespace {

/// SDPA's phase string (getPhaseString) in the convention of the SDPA manual, where "p" is the
/// x problem (our LMIs) and "d" its dual. Checked on SDPA 7.3.16 (Debian): an LMI system with no
/// solution ends "dUNBD" or "pdINF", an objective unbounded below ends "pUNBD". (getPhaseValue()
/// returns the pFEAS_dINF/pINF_dFEAS and pUNBD/dUNBD values swapped with respect to these strings
/// in that version, so it is not used.)
SolverClaim claim_of_phase(const std::string& phase) {
  if (phase == "pdOPT") return SolverClaim::Optimal;
  if (phase == "pFEAS" || phase == "pdFEAS") return SolverClaim::Feasible;
  if (phase == "pINF_dFEAS" || phase == "pdINF" || phase == "dUNBD")
    return SolverClaim::PrimalInfeasible;
  if (phase == "pUNBD" || phase == "pFEAS_dINF") return SolverClaim::PrimalUnbounded;
  return SolverClaim::Unknown;  // noINFO, dFEAS, anything else
}

/// Silences SDPA's diagnostic lines (it writes them to std::cout, e.g. "pUNBD criteria :: ...")
/// for the lifetime of the guard. Not thread-safe with concurrent writers to std::cout.
class CoutSilencer {
 public:
  explicit CoutSilencer(bool active) : active_(active) {
    if (active_) old_ = std::cout.rdbuf(&null_);
  }
  ~CoutSilencer() {
    if (active_) std::cout.rdbuf(old_);
  }
  CoutSilencer(const CoutSilencer&) = delete;
  CoutSilencer& operator=(const CoutSilencer&) = delete;

 private:
  struct NullBuf : std::streambuf {
    int overflow(int c) override { return c == traits_type::eof() ? 0 : c; }
  };
  bool active_;
  NullBuf null_;
  std::streambuf* old_ = nullptr;
};

constexpr double kZero = 0.0;

/// The free variables of a problem, numbered for SDPA: index[i] is variable i's constraint
/// number 1..m (0 for a fixed one), list the free ones in order.
struct FreeVariables {
  std::vector<int> index;
  std::vector<std::size_t> list;
};

/// Numbers the free variables; the fixed ones get their values in x.
FreeVariables number_free_variables(const std::vector<LmiVariable>& vars, Eigen::VectorXd& x) {
  FreeVariables f;
  f.index.assign(vars.size(), 0);
  for (std::size_t i = 0; i < vars.size(); ++i) {
    if (vars[i].fixed) {
      x(static_cast<Eigen::Index>(i)) = *vars[i].fixed;
    } else {
      f.list.push_back(i);
      f.index[i] = static_cast<int>(f.list.size());
    }
  }
  return f;
}

/// The SDP's blocks: the LMIs that depend on a free variable, and the number of bound rows of
/// the LP block.
struct SdpLayout {
  std::vector<std::size_t> blocks;
  std::size_t n_bounds = 0;
};

/// Sorts the LMIs: those depending on a free variable become SDP blocks; a constant one is
/// checked at x, and its name is returned in `violated` when no choice of the free variables
/// can repair it. Throws InputError for a free variable in no LMI and without a bound.
SdpLayout layout_sdp(const LmiProblem& problem, const FreeVariables& free, const Eigen::VectorXd& x,
                     const SdpaOptions& options, std::optional<std::string>& violated) {
  const auto& vars = problem.variables();
  SdpLayout layout;
  std::vector<bool> used(vars.size(), false);
  for (std::size_t j = 0; j < problem.lmi_count(); ++j) {
    const LmiConstraint& c = problem.lmis()[j];
    bool depends = false;
    for (const auto& t : c.terms)
      if (!vars[t.variable.index].fixed && t.coefficient.cwiseAbs().maxCoeff() > kZero) {
        depends = true;
        used[t.variable.index] = true;
      }
    if (depends) {
      layout.blocks.push_back(j);
    } else {
      const Eigen::MatrixXd f = problem.evaluate(LmiId{j}, x);
      const double worst =
          Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(f, Eigen::EigenvaluesOnly)
              .eigenvalues()
              .maxCoeff() +
          c.margin;
      if (worst > options.tolerances.infeasible) {
        violated = c.name;
        return layout;
      }
    }
  }
  for (std::size_t i : free.list) {
    if (vars[i].lower) ++layout.n_bounds;
    if (vars[i].upper) ++layout.n_bounds;
    if (vars[i].lower || vars[i].upper) used[i] = true;
  }
  for (std::size_t i : free.list)
    if (!used[i])
      throw InputError(fmt::format(
          "LMI variable '{}' is free but appears in no LMI and has no bound: the SDP would be "
          "degenerate; fix it or bound it",
          vars[i].name));
  return layout;
}

/// The solver's parameters from the options.
void set_parameters(SDPA& sdpa, const SdpaOptions& options) {
  sdpa.setParameterType(SDPA::PARAMETER_DEFAULT);
  sdpa.setParameterMaxIteration(options.max_iterations);
  sdpa.setParameterEpsilonStar(options.epsilon_star);
  sdpa.setParameterEpsilonDash(options.epsilon_dash);
  sdpa.setParameterLambdaStar(options.lambda_star);
  sdpa.setParameterLowerBound(options.lower_bound);
  sdpa.setParameterUpperBound(options.upper_bound);
  sdpa.setDisplay(options.verbose ? stdout : nullptr);
  sdpa.setResultFile(nullptr);
  sdpa.setNumThreads(1);
}

/// The problem's shape: m constraints, one SDP block per LMI of the layout, then the LP block
/// of the bounds (when there are any).
void input_structure(SDPA& sdpa, const LmiProblem& problem, const SdpLayout& layout, int m) {
  const int n_sdp = static_cast<int>(layout.blocks.size());
  sdpa.inputConstraintNumber(m);
  sdpa.inputBlockNumber(n_sdp + (layout.n_bounds > 0 ? 1 : 0));
  for (int b = 0; b < n_sdp; ++b) {
    const auto& c = problem.lmis()[layout.blocks[static_cast<std::size_t>(b)]];
    sdpa.inputBlockSize(b + 1, static_cast<int>(c.constant.rows()));
    sdpa.inputBlockType(b + 1, SDPA::SDP);
  }
  if (layout.n_bounds > 0) {
    sdpa.inputBlockSize(n_sdp + 1, -static_cast<int>(layout.n_bounds));
    sdpa.inputBlockType(n_sdp + 1, SDPA::LP);
  }
  sdpa.initializeUpperTriangleSpace();
}

/// SDP block b (1-based) from LMI c: F_0 = G_0 + (fixed terms) + eps I, F_k = -(the
/// coefficients of free variable k), upper triangles of their symmetric parts.
void input_lmi_block(SDPA& sdpa, int b, const LmiConstraint& c,
                     const std::vector<LmiVariable>& vars, const FreeVariables& free) {
  const Eigen::Index size = c.constant.rows();
  Eigen::MatrixXd f0 = c.constant + c.margin * Eigen::MatrixXd::Identity(size, size);
  std::vector<Eigen::MatrixXd> fk(free.list.size() + 1);
  for (const auto& t : c.terms) {
    const LmiVariable& v = vars[t.variable.index];
    if (v.fixed) {
      f0 += *v.fixed * t.coefficient;
    } else {
      auto& acc = fk[static_cast<std::size_t>(free.index[t.variable.index])];
      if (acc.size() == 0) acc = Eigen::MatrixXd::Zero(size, size);
      acc -= t.coefficient;
    }
  }
  auto put = [&](int k, const Eigen::MatrixXd& mat) {
    for (Eigen::Index r = 0; r < size; ++r)
      for (Eigen::Index q = r; q < size; ++q) {
        const double v = 0.5 * (mat(r, q) + mat(q, r));
        if (v != 0.0) sdpa.inputElement(k, b, static_cast<int>(r) + 1, static_cast<int>(q) + 1, v);
      }
  };
  put(0, f0);
  for (std::size_t k = 1; k < fk.size(); ++k)
    if (fk[k].size() != 0) put(static_cast<int>(k), fk[k]);
}

/// The LP block of the bounds: x_i - lo >= 0 and hi - x_i >= 0, a diagonal row each.
void input_bounds(SDPA& sdpa, int lp_block, const std::vector<LmiVariable>& vars,
                  const FreeVariables& free, std::size_t n_bounds) {
  int row = 0;
  for (std::size_t i : free.list) {
    if (vars[i].lower) {
      ++row;  // x_i - lo >= 0
      sdpa.inputElement(free.index[i], lp_block, row, row, 1.0);
      if (*vars[i].lower != 0.0) sdpa.inputElement(0, lp_block, row, row, *vars[i].lower);
    }
    if (vars[i].upper) {
      ++row;  // hi - x_i >= 0
      sdpa.inputElement(free.index[i], lp_block, row, row, -1.0);
      if (*vars[i].upper != 0.0) sdpa.inputElement(0, lp_block, row, row, -*vars[i].upper);
    }
  }
  AWQUAD_ASSERT(row == static_cast<int>(n_bounds), "SdpaBackend: bound count mismatch");
}

/// The solution and SDPA's report of it into out.
void read_result(SDPA& sdpa, const FreeVariables& free, SolverOutput& out) {
  const double* y = sdpa.getResultXVec();
  for (std::size_t i : free.list) out.x(static_cast<Eigen::Index>(i)) = y[free.index[i] - 1];
  char buf[64] = {};
  sdpa.getPhaseString(buf);
  out.phase = buf;
  while (!out.phase.empty() && out.phase.back() == ' ') out.phase.pop_back();
  out.claim = claim_of_phase(out.phase);
  out.iterations = sdpa.getIteration();
  out.primal_objective = sdpa.getPrimalObj();
  out.dual_objective = sdpa.getDualObj();
  out.primal_error = sdpa.getPrimalError();
  out.dual_error = sdpa.getDualError();
}

/// One BLAS thread for the length of a solve. OpenBLAS (the BLAS Debian's SDPA runs on) starts
/// a thread per core and keeps them spinning between calls; on the small dense blocks of these
/// LMIs that costs more than it gains, and on a machine whose cores are busy (a course or a
/// sweep on every core) it turned a 0.6 s design into 12-21 s (docs/design.md). The functions
/// are looked up at run time, so another BLAS (without them) is left as it is, and the
/// caller's thread count (numpy in the same process shares the library) is restored after.
class OneBlasThread {
 public:
  OneBlasThread() {
    get_ = lookup<int (*)()>("openblas_get_num_threads");
    set_ = lookup<void (*)(int)>("openblas_set_num_threads");
    if (get_ && set_) {
      saved_ = get_();
      if (saved_ != 1) set_(1);
    }
  }
  ~OneBlasThread() {
    if (get_ && set_ && saved_ != 1) set_(saved_);
  }
  OneBlasThread(const OneBlasThread&) = delete;
  OneBlasThread& operator=(const OneBlasThread&) = delete;

 private:
  template <class F>
  static F lookup(const char* name) {
    void* p = dlsym(RTLD_DEFAULT, name);
    F f = nullptr;
    if (p) std::memcpy(&f, &p, sizeof f);  // object pointer -> function pointer (POSIX)
    return f;
  }
  int (*get_)() = nullptr;
  void (*set_)(int) = nullptr;
  int saved_ = 1;
};

}  // namespace

SdpaBackend::SdpaBackend(SdpaOptions options) : options_(std::move(options)) {
  options_.validate();
}

std::string SdpaBackend::name() const { return "SDPA 7 (callable library)"; }

LmiResult SdpaBackend::solve(const LmiProblem& problem) const {
  options_.validate();
  const std::size_t n = problem.variable_count();
  const auto& vars = problem.variables();

  SolverOutput out;
  out.x = Eigen::VectorXd::Zero(static_cast<Eigen::Index>(n));
  // Free variables -> SDPA constraint numbers 1..m.
  const FreeVariables free = number_free_variables(vars, out.x);
  if (free.list.empty()) {  // nothing to solve: check the given point
    out.claim = SolverClaim::NotRun;
    out.phase = "not run";
    return assess_solution(problem, out, options_.tolerances);
  }
  std::optional<std::string> violated;
  const SdpLayout layout = layout_sdp(problem, free, out.x, options_, violated);
  if (violated) {
    // No choice of the free variables can repair it: infeasible without solving.
    out.claim = SolverClaim::PrimalInfeasible;
    out.phase = fmt::format("not run: LMI '{}' has no free variable and is violated", *violated);
    return assess_solution(problem, out, options_.tolerances);
  }
  const int m = static_cast<int>(free.list.size());
  const int n_sdp = static_cast<int>(layout.blocks.size());
  AWQUAD_ASSERT(n_sdp + (layout.n_bounds > 0 ? 1 : 0) > 0,
                "SdpaBackend: a free variable without any block");

  static std::mutex sdpa_mutex;
  const std::lock_guard<std::mutex> lock(sdpa_mutex);
  const OneBlasThread one_blas_thread;
  const CoutSilencer silence(options_.quiet && !options_.verbose);
  SDPA sdpa;
  set_parameters(sdpa, options_);
  input_structure(sdpa, problem, layout, m);
  for (std::size_t i : free.list) {
    const double ci = problem.objective()[i];
    if (ci != 0.0) sdpa.inputCVec(free.index[i], ci);
  }
  for (int b = 0; b < n_sdp; ++b)
    input_lmi_block(sdpa, b + 1, problem.lmis()[layout.blocks[static_cast<std::size_t>(b)]], vars,
                    free);
  if (layout.n_bounds > 0) input_bounds(sdpa, n_sdp + 1, vars, free, layout.n_bounds);

  sdpa.initializeUpperTriangle();
  sdpa.initializeSolve();
  sdpa.solve();
  read_result(sdpa, free, out);
  return assess_solution(problem, out, options_.tolerances);
}

}  // namespace awquad::design
