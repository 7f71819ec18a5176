#include "bruce/ode/cvode_solver.hpp"

#include <cvode/cvode.h>
#include <nvector/nvector_serial.h>
#include <sundials/sundials_context.h>
#include <sunlinsol/sunlinsol_dense.h>
#include <sunmatrix/sunmatrix_dense.h>

#include <Eigen/LU>

#include <cmath>
#include <cstdio>
#include <cstring>
#include <stdexcept>

namespace bruce::ode {

namespace {

// A matrix-based direct linear solver for CVODE's Newton systems (I - gamma J) x = b: dense LU
// with partial pivoting from Eigen (blocked and vectorised), on the SUNDenseMatrix CVODE forms.
// SUNDIALS' own dense LU is unblocked; for n ~ 64 the factorisation dominated the run time.
struct EigenLu {
  Eigen::PartialPivLU<Eigen::MatrixXd> lu;  // full system, or the Schur complement
  Eigen::MatrixXd A;
  // Schur complement on the partition P (eliminable, A_PP = I) / S (the rest).
  std::vector<int> P, S;
  Eigen::MatrixXd A_PS, A_SP, schur;
  Eigen::VectorXd bS, bP, xS;
  bool use_schur = false;
  long schur_setups = 0;
  sunindextype last_flag = 0;
  // Own linear system (CvodeSolver's linSysCb): CVODE's matrix A stays unused; the Jacobian
  // lives here, its blocks gathered once per evaluation, and a setup forms the Newton matrix
  // (or its Schur complement) for the gamma CVODE passed.
  bool own_system = false;
  Eigen::MatrixXd J, J_PS, J_SP, J_SS;
  bool j_pp_zero = false;  // J_PP == 0: the Newton matrix is the identity on P x P
  double gamma = 0;
};
SUNLinearSolver_Type eluType(SUNLinearSolver) { return SUNLINEARSOLVER_DIRECT; }
SUNLinearSolver_ID eluId(SUNLinearSolver) { return SUNLINEARSOLVER_CUSTOM; }
int eluInit(SUNLinearSolver) { return SUNLS_SUCCESS; }

bool identityOnP(const Eigen::Map<const Eigen::MatrixXd>& M, const std::vector<int>& P) {
  for (int j : P)
    for (int i : P)
      if (M(i, j) != (i == j ? 1.0 : 0.0)) return false;
  return true;
}

/// The LU of the Newton matrix M = I - gamma J, or of its Schur complement on S when M is the
/// identity on P x P: [I A_PS; A_SP A_SS] -> schur = A_SS - A_SP A_PS.
int factorize(EigenLu* c) {
  c->lu.compute(c->use_schur ? c->schur : c->A);
  if (c->use_schur) ++c->schur_setups;
  // A zero pivot makes the factor unusable: ask CVODE to retry with a smaller step.
  const double d = c->lu.matrixLU().diagonal().cwiseAbs().minCoeff();
  c->last_flag = (d > 0 && std::isfinite(d)) ? 0 : 1;
  return c->last_flag ? SUNLS_LUFACT_FAIL : SUNLS_SUCCESS;
}

int eluSetup(SUNLinearSolver S, SUNMatrix Mat) {
  auto* c = static_cast<EigenLu*>(S->content);
  if (c->own_system) {
    // From the cached blocks, with the arithmetic CVODE's scale-add and the gather did on the
    // whole matrix (M_ij = J_ij (-gamma), + 1 on the diagonal): the same bits, without the
    // 65 x 65 copy, scale and gather at every setup.
    const double g = -c->gamma;
    c->use_schur = !c->P.empty() && c->j_pp_zero;
    if (c->use_schur) {
      c->A_PS = c->J_PS * g;
      c->A_SP = c->J_SP * g;
      c->schur = c->J_SS * g;
      c->schur.diagonal().array() += 1.0;
      c->schur.noalias() -= c->A_SP * c->A_PS;
    } else {
      c->A = c->J * g;
      c->A.diagonal().array() += 1.0;
    }
    return factorize(c);
  }
  const auto n = static_cast<Eigen::Index>(SUNDenseMatrix_Rows(Mat));
  const Eigen::Map<const Eigen::MatrixXd> M(SUNDenseMatrix_Data(Mat), n, n);
  c->use_schur = !c->P.empty() && identityOnP(M, c->P);
  if (c->use_schur) {
    c->A_PS = M(c->P, c->S);
    c->A_SP = M(c->S, c->P);
    c->schur = M(c->S, c->S);
    c->schur.noalias() -= c->A_SP * c->A_PS;
  } else {
    c->A = M;
  }
  return factorize(c);
}

int eluSolve(SUNLinearSolver S, SUNMatrix Mat, N_Vector x, N_Vector b, realtype) {
  auto* c = static_cast<EigenLu*>(S->content);
  const auto n = static_cast<Eigen::Index>(SUNDenseMatrix_Rows(Mat));
  Eigen::Map<Eigen::VectorXd> xv(N_VGetArrayPointer(x), n);
  const Eigen::Map<const Eigen::VectorXd> bv(N_VGetArrayPointer(b), n);
  if (c->use_schur) {
    // x_S = schur^-1 (b_S - A_SP b_P); x_P = b_P - A_PS x_S.
    c->bS = bv(c->S);
    c->bP = bv(c->P);
    c->bS.noalias() -= c->A_SP * c->bP;
    c->xS = c->lu.solve(c->bS);
    c->bP.noalias() -= c->A_PS * c->xS;
    xv(c->S) = c->xS;
    xv(c->P) = c->bP;
  } else {
    xv = c->lu.solve(bv);
  }
  return SUNLS_SUCCESS;
}
sunindextype eluLastFlag(SUNLinearSolver S) { return static_cast<EigenLu*>(S->content)->last_flag; }
int eluFree(SUNLinearSolver S) {
  if (!S) return SUNLS_SUCCESS;
  delete static_cast<EigenLu*>(S->content);
  S->content = nullptr;
  SUNLinSolFreeEmpty(S);
  return SUNLS_SUCCESS;
}

SUNLinearSolver makeEigenLu(int n, const std::vector<int>& eliminable, SUNContext ctx) {
  SUNLinearSolver S = SUNLinSolNewEmpty(ctx);
  if (!S) return nullptr;
  S->ops->gettype = eluType;
  S->ops->getid = eluId;
  S->ops->initialize = eluInit;
  S->ops->setup = eluSetup;
  S->ops->solve = eluSolve;
  S->ops->lastflag = eluLastFlag;
  S->ops->free = eluFree;
  auto* c = new EigenLu;
  c->A.resize(n, n);
  std::vector<char> inP(static_cast<std::size_t>(n), 0);
  for (int i : eliminable)
    if (i >= 0 && i < n) inP[static_cast<std::size_t>(i)] = 1;
  for (int i = 0; i < n; ++i) (inP[static_cast<std::size_t>(i)] ? c->P : c->S).push_back(i);
  if (c->S.empty()) c->P.clear();
  S->content = c;
  return S;
}

// CVODE forms its Newton matrix by SUNMatCopy (saved Jacobian -> A) and SUNMatScaleAddI
// (A = -gamma A + I) at every setup. SUNDIALS' dense versions walk the matrix element by element
// through column pointers (10 % of a run at rtol 1e-6 here); these do the same arithmetic (one
// multiply per element, then + 1 on the diagonal: bit-identical results) on the contiguous
// column-major data. The clone carries them too, since CVODE's saved Jacobian is a clone of A.
int denseCopyContiguous(SUNMatrix A, SUNMatrix B) {
  if (SUNDenseMatrix_Rows(A) != SUNDenseMatrix_Rows(B) ||
      SUNDenseMatrix_Columns(A) != SUNDenseMatrix_Columns(B))
    return SUNMAT_ILL_INPUT;
  std::memcpy(SUNDenseMatrix_Data(B), SUNDenseMatrix_Data(A),
              sizeof(realtype) * static_cast<std::size_t>(SUNDenseMatrix_LData(A)));
  return SUNMAT_SUCCESS;
}
int denseScaleAddIContiguous(realtype c, SUNMatrix A) {
  const auto r = static_cast<Eigen::Index>(SUNDenseMatrix_Rows(A));
  const auto n = static_cast<Eigen::Index>(SUNDenseMatrix_Columns(A));
  Eigen::Map<Eigen::MatrixXd> M(SUNDenseMatrix_Data(A), r, n);
  M *= c;
  M.diagonal().array() += 1.0;
  return SUNMAT_SUCCESS;
}
void useContiguousOps(SUNMatrix A);
SUNMatrix denseCloneContiguous(SUNMatrix A) {
  SUNMatrix B = SUNMatClone_Dense(A);
  if (B) useContiguousOps(B);
  return B;
}
void useContiguousOps(SUNMatrix A) {
  A->ops->copy = denseCopyContiguous;
  A->ops->scaleaddi = denseScaleAddIContiguous;
  A->ops->clone = denseCloneContiguous;
}

}  // namespace

struct CvodeSolver::Impl {
  OdeSystem& sys;
  CvodeOptions opt;
  int n = 0;
  SUNContext ctx = nullptr;
  N_Vector y = nullptr;
  N_Vector abstol = nullptr;
  SUNMatrix A = nullptr;
  SUNLinearSolver LS = nullptr;
  void* mem = nullptr;
  bool initialised = false;
  long reinits = 0;
  long restarts = 0;
  CvodeCounters carried;  // totals before the last counter-keeping restart
  std::string message;

  Impl(OdeSystem& s, const CvodeOptions& o) : sys(s), opt(o), n(s.size()) {
    if (opt.atol == 0) opt.atol = opt.rtol / 100.0;  // the documented default
  }

  static int rhsCb(realtype t, N_Vector yv, N_Vector ydot, void* user) {
    auto* self = static_cast<Impl*>(user);
    return self->sys.rhs(t, N_VGetArrayPointer(yv), N_VGetArrayPointer(ydot));
  }
  static int jacCb(realtype t, N_Vector yv, N_Vector fy, SUNMatrix J, void* user, N_Vector, N_Vector,
                   N_Vector) {
    auto* self = static_cast<Impl*>(user);
    // SUNDenseMatrix data is column-major, n x n contiguous.
    return self->sys.jacobian(t, N_VGetArrayPointer(yv), N_VGetArrayPointer(fy), SUNDenseMatrix_Data(J));
  }
  /// CVODE's linear-system function (CVodeSetLinSysFn) for the analytic Jacobian and Eigen's
  /// LU: a new Jacobian (jok false) goes into the solver's own matrix and its blocks; the
  /// Newton matrix for gamma is formed by the linear solver's setup, which CVODE calls next.
  /// CVODE decides jok, counts the evaluations and calls the setup exactly as with its own
  /// function (cvLsLinSys), whose copy and scale-add of A this replaces.
  static int linSysCb(realtype t, N_Vector yv, N_Vector fy, SUNMatrix, booleantype jok, booleantype* jcur,
                      realtype gamma, void* user, N_Vector, N_Vector, N_Vector) {
    auto* self = static_cast<Impl*>(user);
    auto* c = static_cast<EigenLu*>(self->LS->content);
    if (!jok) {
      *jcur = SUNTRUE;
      c->J.setZero();
      const int r = self->sys.jacobian(t, N_VGetArrayPointer(yv), N_VGetArrayPointer(fy), c->J.data());
      if (r != 0) return r;
      c->j_pp_zero = !c->P.empty() && c->J(c->P, c->P).isZero(0.0);
      if (c->j_pp_zero) {
        c->J_PS = c->J(c->P, c->S);
        c->J_SP = c->J(c->S, c->P);
        c->J_SS = c->J(c->S, c->S);
      }
    } else {
      *jcur = SUNFALSE;
    }
    c->gamma = gamma;
    return 0;
  }
  static void errCb(int code, const char* module, const char* function, char* msg, void* user) {
    auto* self = static_cast<Impl*>(user);
    char buf[512];
    std::snprintf(buf, sizeof buf, "%s/%s (flag %d): %s", module, function, code, msg);
    self->message = buf;
  }

  void check(int flag, const char* what) const {
    if (flag < 0) throw std::runtime_error(std::string("CVODE setup failed in ") + what);
  }

  void create(double t0, const double* y0) {
    if (SUNContext_Create(nullptr, &ctx) != 0) throw std::runtime_error("SUNContext_Create failed");
    y = N_VNew_Serial(n, ctx);
    abstol = N_VNew_Serial(n, ctx);
    std::memcpy(N_VGetArrayPointer(y), y0, sizeof(double) * static_cast<size_t>(n));
    double* a = N_VGetArrayPointer(abstol);
    for (int i = 0; i < n; ++i) a[i] = opt.atol * sys.absTolScale(i);
    mem = CVodeCreate(CV_BDF, ctx);
    if (!mem) throw std::runtime_error("CVodeCreate failed");
    check(CVodeInit(mem, rhsCb, t0, y), "CVodeInit");
    check(CVodeSetUserData(mem, this), "CVodeSetUserData");
    check(CVodeSetErrHandlerFn(mem, errCb, this), "CVodeSetErrHandlerFn");
    check(CVodeSVtolerances(mem, opt.rtol, abstol), "CVodeSVtolerances");
    check(CVodeSetMaxOrd(mem, opt.max_order), "CVodeSetMaxOrd");
    check(CVodeSetMaxNumSteps(mem, opt.max_num_steps), "CVodeSetMaxNumSteps");
    if (opt.max_step > 0) check(CVodeSetMaxStep(mem, opt.max_step), "CVodeSetMaxStep");
    A = SUNDenseMatrix(n, n, ctx);
    if (A) useContiguousOps(A);
    LS = opt.eigen_lu ? makeEigenLu(n, opt.schur ? sys.eliminableStates() : std::vector<int>{}, ctx)
                      : SUNLinSol_Dense(y, A, ctx);
    if (!LS) throw std::runtime_error("linear solver creation failed");
    check(CVodeSetLinearSolver(mem, LS, A), "CVodeSetLinearSolver");
    if (opt.use_system_jacobian && sys.hasJacobian()) {
      if (opt.eigen_lu) {
        auto* c = static_cast<EigenLu*>(LS->content);
        c->own_system = true;
        c->J.setZero(n, n);
        check(CVodeSetLinSysFn(mem, linSysCb), "CVodeSetLinSysFn");
      } else {
        check(CVodeSetJacFn(mem, jacCb), "CVodeSetJacFn");
      }
    }
    if (opt.jacobian_every > 0)
      check(CVodeSetJacEvalFrequency(mem, opt.jacobian_every), "CVodeSetJacEvalFrequency");
    if (opt.lsetup_every > 0)
      check(CVodeSetLSetupFrequency(mem, opt.lsetup_every), "CVodeSetLSetupFrequency");
    if (opt.nonlin_conv_coef > 0)
      check(CVodeSetNonlinConvCoef(mem, opt.nonlin_conv_coef), "CVodeSetNonlinConvCoef");
    if (opt.delta_gamma_max_lsetup > 0)
      check(CVodeSetDeltaGammaMaxLSetup(mem, opt.delta_gamma_max_lsetup), "CVodeSetDeltaGammaMaxLSetup");
    initialised = true;
  }

  ~Impl() {
    if (mem) CVodeFree(&mem);
    if (LS) SUNLinSolFree(LS);
    if (A) SUNMatDestroy(A);
    if (abstol) N_VDestroy(abstol);
    if (y) N_VDestroy(y);
    if (ctx) SUNContext_Free(&ctx);
  }
};

CvodeSolver::CvodeSolver(OdeSystem& system, const CvodeOptions& options)
    : impl_(std::make_unique<Impl>(system, options)) {
  if (impl_->n <= 0) throw std::invalid_argument("CvodeSolver: system has no states");
  if (!(options.rtol > 0) || !(options.atol >= 0))
    throw std::invalid_argument("CvodeSolver: rtol must be positive and atol non-negative");
}

CvodeSolver::~CvodeSolver() = default;

void CvodeSolver::reset(double t0, const double* y0) {
  if (!impl_->initialised) {
    impl_->create(t0, y0);
    return;
  }
  std::memcpy(N_VGetArrayPointer(impl_->y), y0, sizeof(double) * static_cast<size_t>(impl_->n));
  impl_->check(CVodeReInit(impl_->mem, t0, impl_->y), "CVodeReInit");
  impl_->check(CVodeSetInitStep(impl_->mem, 0.0), "CVodeSetInitStep");  // estimate h0 afresh
  impl_->carried = CvodeCounters{};                                     // CVODE's own counters restart here
  ++impl_->reinits;
}

void CvodeSolver::restartAt(double t0, const double* y0, bool keep_counters) {
  double h = 0;
  CVodeGetLastStep(impl_->mem, &h);
  const CvodeCounters before = counters();
  const long reinits = impl_->reinits;
  reset(t0, y0);
  if (keep_counters) {
    impl_->carried = before;
    impl_->reinits = reinits;
    ++impl_->restarts;
  }
  if (h > 0) CVodeSetInitStep(impl_->mem, h);
}

void CvodeSolver::setStopTime(double tstop) {
  impl_->check(CVodeSetStopTime(impl_->mem, tstop), "CVodeSetStopTime");
}

int CvodeSolver::advance(double tout, double* yout) {
  double tret = 0;
  int flag = CVode(impl_->mem, tout, impl_->y, &tret, CV_NORMAL);
  if (flag < 0) return flag;
  std::memcpy(yout, N_VGetArrayPointer(impl_->y), sizeof(double) * static_cast<size_t>(impl_->n));
  return 0;
}

double CvodeSolver::time() const {
  double t = 0;
  CVodeGetCurrentTime(impl_->mem, &t);
  return t;
}

CvodeCounters CvodeSolver::counters() const {
  CvodeCounters c;
  if (!impl_->initialised) return c;
  void* m = impl_->mem;
  CVodeGetNumSteps(m, &c.steps);
  CVodeGetNumRhsEvals(m, &c.rhs_evals);
  CVodeGetNumLinRhsEvals(m, &c.rhs_evals_jacobian);
  CVodeGetNumJacEvals(m, &c.jacobian_evals);
  CVodeGetNumLinSolvSetups(m, &c.linear_setups);
  CVodeGetNumNonlinSolvIters(m, &c.newton_iterations);
  CVodeGetNumNonlinSolvConvFails(m, &c.newton_failures);
  CVodeGetNumErrTestFails(m, &c.error_test_failures);
  CVodeGetLastOrder(m, &c.last_order);
  CVodeGetLastStep(m, &c.last_step);
  CvodeCounters k = impl_->carried;  // carried totals; last order/step are this run's
  k.reinits = k.schur_setups = k.restarts = 0;
  k.last_order = c.last_order;
  k.last_step = c.last_step;
  c += k;
  c.reinits = impl_->reinits;
  c.restarts = impl_->restarts;
  if (impl_->opt.eigen_lu && impl_->LS)
    c.schur_setups = static_cast<EigenLu*>(impl_->LS->content)->schur_setups;
  return c;
}

int CvodeSolver::dominantErrorComponent() const {
  if (!impl_->initialised) return -1;
  N_Vector ele = N_VClone(impl_->y), w = N_VClone(impl_->y);
  int best = -1;
  if (CVodeGetEstLocalErrors(impl_->mem, ele) >= 0 && CVodeGetErrWeights(impl_->mem, w) >= 0) {
    const double* e = N_VGetArrayPointer(ele);
    const double* wt = N_VGetArrayPointer(w);
    double m = -1;
    for (int i = 0; i < impl_->n; ++i)
      if (std::abs(e[i] * wt[i]) > m) {
        m = std::abs(e[i] * wt[i]);
        best = i;
      }
  }
  N_VDestroy(ele);
  N_VDestroy(w);
  return best;
}

const std::string& CvodeSolver::errorMessage() const { return impl_->message; }

}  // namespace bruce::ode
