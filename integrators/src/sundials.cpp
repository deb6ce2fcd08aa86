// The compiled core of the SUNDIALS schemes (see varp/integrators/sundials.hpp for the contract).
//
// One driver loop serves the four schemes: SUNDIALS runs in one-step mode with the stop time set to
// the next discontinuity (or tf); after every return the coordinates are turned back into (R, x),
// the system's after_step and the observer run, and the integrator is re-initialised where the
// vector field or the chart changed (event reached, after_step true, chart switch).
#include "varp/integrators/sundials/sundials.hpp"

#include <arkode/arkode_butcher_erk.h>
#include <arkode/arkode_erkstep.h>
#include <cvode/cvode.h>
#include <cvode/cvode_proj.h>
#include <nvector/nvector_serial.h>
#include <sundials/sundials_context.h>
#include <sunlinsol/sunlinsol_dense.h>
#include <sunmatrix/sunmatrix_dense.h>
#include <sunnonlinsol/sunnonlinsol_fixedpoint.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <exception>
#include <limits>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

#include "varp/lie/so3.hpp"

namespace varp::sundials::detail {
namespace {

static_assert(CV_SUCCESS == ARK_SUCCESS && CV_TSTOP_RETURN == ARK_TSTOP_RETURN &&
                  CV_ROOT_RETURN == ARK_ROOT_RETURN && CV_TOO_MUCH_WORK == ARK_TOO_MUCH_WORK &&
                  CV_WARNING == ARK_WARNING && CV_ERR_FAILURE == ARK_ERR_FAILURE &&
                  CV_CONV_FAILURE == ARK_CONV_FAILURE,
              "the driver relies on CVODE and ARKODE sharing these return codes");

// Above this |psi| a trial stage is rejected (recoverable RHS failure): dexp^-1 is singular at 2 pi.
constexpr double kPsiLimit = 2.0 * so3::kPi - 0.5;

std::string fmt(double x) {
  std::ostringstream os;
  os.precision(17);
  os << x;
  return os.str();
}

std::string fmt_short(double x) {
  std::ostringstream os;
  os.precision(6);
  os << x;
  return os.str();
}

// ---------------------------------------------------------------------------------------------
// RAII owners of the SUNDIALS objects. Destruction order matters (integrator memory before the
// linear/nonlinear solvers and vectors it uses, the context last): see Run below.

struct Context {
  SUNContext ctx = nullptr;
  Context() {
    if (SUNContext_Create(nullptr, &ctx) != 0 || ctx == nullptr)
      throw IntegratorFailure("SUNDIALS: SUNContext_Create failed", 0.0);
  }
  ~Context() {
    if (ctx) SUNContext_Free(&ctx);
  }
  Context(const Context&) = delete;
  Context& operator=(const Context&) = delete;
};

struct Vector {
  N_Vector v = nullptr;
  Vector(sunindextype n, SUNContext ctx) : v(N_VNew_Serial(n, ctx)) {
    if (!v) throw IntegratorFailure("SUNDIALS: N_VNew_Serial failed", 0.0);
  }
  ~Vector() {
    if (v) N_VDestroy(v);
  }
  Vector(const Vector&) = delete;
  Vector& operator=(const Vector&) = delete;
  double* data() const { return N_VGetArrayPointer(v); }
};

struct MatrixOwner {
  SUNMatrix A = nullptr;
  ~MatrixOwner() {
    if (A) SUNMatDestroy(A);
  }
};
struct LinSolOwner {
  SUNLinearSolver LS = nullptr;
  ~LinSolOwner() {
    if (LS) SUNLinSolFree(LS);
  }
};
struct NonlinSolOwner {
  SUNNonlinearSolver NLS = nullptr;
  ~NonlinSolOwner() {
    if (NLS) SUNNonlinSolFree(NLS);
  }
};
struct CvodeOwner {
  void* mem = nullptr;
  ~CvodeOwner() {
    if (mem) CVodeFree(&mem);
  }
};
struct ErkOwner {
  void* mem = nullptr;
  ~ErkOwner() {
    if (mem) ERKStepFree(&mem);
  }
};

/// SUNDIALS returns the flag names in malloc'd storage.
std::string owned_name(char* s) {
  if (!s) return "unknown flag";
  std::string r(s);
  std::free(s);
  return r;
}

// ---------------------------------------------------------------------------------------------
// The user data of every callback.

struct Core {
  Core(Method m_, const Problem& p_, const IntegratorOptions& o_)
      : m(m_), p(p_), o(o_), quat(m_ == Method::cvode_bdf_quat), off(quat ? 4 : 3), ny(off + p_.n) {}

  Method m;
  const Problem& p;
  const IntegratorOptions& o;
  bool quat;  // coordinates: quaternion (true) or exponential coordinates around Rc
  int off;    // index of x in y
  int ny;     // SUNDIALS' dimension
  Mat3 Rc = Mat3::Identity();  // chart centre (exponential coordinates)
  double seg_end = 0.0;        // the field is evaluated at t < seg_end only (see set_segment)
  double seg_left = 0.0;       // the largest double below seg_end
  std::size_t rhs_count = 0;
  std::size_t proj_count = 0;
  std::exception_ptr pending;  // exception thrown by the system inside a callback
  std::string sundials_msg;    // last error message from SUNDIALS' error handler

  void set_segment(double b) {
    seg_end = b;
    seg_left = std::nextafter(b, -std::numeric_limits<double>::infinity());
  }

  /// R of the coordinates y.
  Mat3 attitude(const double* y) const {
    if (quat) {
      Eigen::Quaterniond q(y[0], y[1], y[2], y[3]);
      q.normalize();
      return q.toRotationMatrix();
    }
    return Rc * so3::Exp(Vec3(y[0], y[1], y[2]));
  }

  [[noreturn]] void fail(const std::string& flag, double t, const std::string& detail = "") const {
    std::string msg = std::string(name(m)) + ": " + flag + " at t = " + fmt(t) + " s";
    const std::string& d = detail.empty() ? sundials_msg : detail;
    if (!d.empty()) msg += ": " + d;
    throw IntegratorFailure(msg, t);
  }
};

int rhs_cb(sunrealtype t, N_Vector yv, N_Vector ydot, void* ud) {
  Core& c = *static_cast<Core*>(ud);
  try {
    ++c.rhs_count;
    const double* y = N_VGetArrayPointer(yv);
    double* f = N_VGetArrayPointer(ydot);
    for (int i = 0; i < c.ny; ++i)
      if (!std::isfinite(y[i])) return 1;  // recoverable: SUNDIALS retries with a smaller step
    const double te = t < c.seg_end ? t : c.seg_left;  // left limit at the segment's end
    Vec3 xi;
    if (c.quat) {
      const Eigen::Map<const Eigen::Vector4d> q(y);
      const double nq = q.norm();
      if (!(nq > 0.0)) return 1;
      const Eigen::Quaterniond u(q[0] / nq, q[1] / nq, q[2] / nq, q[3] / nq);
      c.p.rhs(c.p.ctx, te, u.toRotationMatrix(), y + 4, xi.data(), f + 4);
      // pdot = 1/2 p * (0, xi): (w, v) * (0, xi) = (-v.xi, w xi + v x xi). With the unnormalised p
      // the flow keeps |p| constant (pdot . p = 0).
      const Vec3 v(q[1], q[2], q[3]);
      f[0] = -0.5 * v.dot(xi);
      Eigen::Map<Vec3> pdot_v(f + 1);
      pdot_v = 0.5 * (q[0] * xi + v.cross(xi));
    } else {
      const Vec3 psi(y[0], y[1], y[2]);
      if (!(psi.norm() < kPsiLimit)) return 1;
      c.p.rhs(c.p.ctx, te, c.Rc * so3::Exp(psi), y + 3, xi.data(), f + 3);
      Eigen::Map<Vec3> psidot(f);
      psidot = so3::dexp_inv(psi, xi);  // psidot = J_r^-1(psi) xi
    }
    for (int i = 0; i < c.ny; ++i)
      if (!std::isfinite(f[i])) return 1;
    return 0;
  } catch (...) {
    c.pending = std::current_exception();
    return -1;
  }
}

/// g = |psi| - psi_max: the chart is re-centred at its root.
int root_cb(sunrealtype, N_Vector yv, sunrealtype* g, void* ud) {
  const Core& c = *static_cast<const Core*>(ud);
  const double* y = N_VGetArrayPointer(yv);
  g[0] = Vec3(y[0], y[1], y[2]).norm() - c.o.psi_max;
  return 0;
}

/// Projection onto |p| = 1 (CVodeSetProjFn): the Euclidean orthogonal projection p -> p / |p|
/// (corr = p/|p| - p, x untouched), and the error estimate projected with the same (linearised)
/// projector, err_p <- err_p - (u . err_p) u, u = p/|p|: the component normal to the sphere is what
/// the projection removes (CVODE then recomputes the error norm from it). err is NULL when CVODE
/// does not want the error projected.
int proj_cb(sunrealtype, N_Vector ycur, N_Vector corr, sunrealtype, N_Vector err, void* ud) {
  Core& c = *static_cast<Core*>(ud);
  const double* y = N_VGetArrayPointer(ycur);
  double* d = N_VGetArrayPointer(corr);
  const Eigen::Map<const Eigen::Vector4d> q(y);
  const double nq = q.norm();
  if (!(nq > 0.0) || !std::isfinite(nq)) return 1;  // recoverable: smaller step
  const Eigen::Vector4d u = q / nq;
  Eigen::Map<Eigen::Vector4d> dq(d);
  dq = u - q;
  for (int i = 4; i < c.ny; ++i) d[i] = 0.0;
  if (err) {
    Eigen::Map<Eigen::Vector4d> e(N_VGetArrayPointer(err));
    e -= u.dot(e) * u;
  }
  ++c.proj_count;
  return 0;
}

void err_cb(int code, const char* module, const char* function, char* msg, void* ud) {
  if (code == CV_WARNING) return;  // warnings (e.g. t + h == t) are not failures
  Core& c = *static_cast<Core*>(ud);
  c.sundials_msg = std::string(module ? module : "?") + "/" + (function ? function : "?") + ": " +
                   (msg ? msg : "");
}

// ---------------------------------------------------------------------------------------------
// The two SUNDIALS packages behind one small interface.

class Solver {
 public:
  virtual ~Solver() = default;
  virtual int step(double tout, N_Vector y, double* tret) = 0;
  virtual void reinit(double t, N_Vector y) = 0;
  virtual void set_stop(double t) = 0;
  virtual void set_init_step(double h) = 0;
  virtual double next_step() = 0;
  virtual double current_time() = 0;
  virtual std::string flag_name(int flag) = 0;
  /// Accumulates the counters since the last re-initialisation into s.
  void harvest(IntegratorStats& s) {
    long nst = 0, netf = 0;
    counters(nst, netf);
    s.steps += static_cast<std::size_t>(std::max(0L, nst - nst0_));
    s.rejected += static_cast<std::size_t>(std::max(0L, netf - netf0_));
    nst0_ = nst;
    netf0_ = netf;
  }
  /// After a re-initialisation: counters restart from whatever SUNDIALS reports now.
  void rebase() { counters(nst0_, netf0_); }

 protected:
  explicit Solver(Core& c) : c_(c) {}
  virtual void counters(long& nst, long& netf) = 0;
  void check(int flag, const char* fn) {
    if (flag < 0) c_.fail(flag_name(flag), current_time(), std::string(fn) + " failed" +
                                                  (c_.sundials_msg.empty() ? "" : ": " + c_.sundials_msg));
  }
  Core& c_;

 private:
  long nst0_ = 0, netf0_ = 0;
};

class Cvode final : public Solver {
 public:
  Cvode(Core& c, SUNContext ctx, N_Vector y, double t0, double h0) : Solver(c) {
    const bool bdf = c.m == Method::cvode_bdf_quat;
    mem_.mem = CVodeCreate(bdf ? CV_BDF : CV_ADAMS, ctx);
    if (!mem_.mem) c.fail("CVodeCreate returned NULL", t0);
    check(CVodeSetErrHandlerFn(mem_.mem, err_cb, &c), "CVodeSetErrHandlerFn");
    check(CVodeInit(mem_.mem, rhs_cb, t0, y), "CVodeInit");
    check(CVodeSetUserData(mem_.mem, &c), "CVodeSetUserData");
    check(CVodeSStolerances(mem_.mem, c.o.rtol, c.o.atol), "CVodeSStolerances");
    check(CVodeSetMaxStep(mem_.mem, c.o.dt_max), "CVodeSetMaxStep");
    check(CVodeSetMinStep(mem_.mem, c.o.dt_min), "CVodeSetMinStep");
    check(CVodeSetMaxNumSteps(mem_.mem, 500), "CVodeSetMaxNumSteps");  // per call = per step here
    check(CVodeSetInitStep(mem_.mem, h0), "CVodeSetInitStep");
    if (bdf) {
      // Newton (CVODE's default nonlinear solver) with the dense direct linear solver and a
      // difference-quotient Jacobian; projection onto |p| = 1 after every step.
      A_.A = SUNDenseMatrix(c.ny, c.ny, ctx);
      if (!A_.A) c.fail("SUNDenseMatrix returned NULL", t0);
      LS_.LS = SUNLinSol_Dense(y, A_.A, ctx);
      if (!LS_.LS) c.fail("SUNLinSol_Dense returned NULL", t0);
      check(CVodeSetLinearSolver(mem_.mem, LS_.LS, A_.A), "CVodeSetLinearSolver");
      check(CVodeSetProjFn(mem_.mem, proj_cb), "CVodeSetProjFn");
      check(CVodeSetProjErrEst(mem_.mem, SUNTRUE), "CVodeSetProjErrEst");
    } else {
      // Adams is for non-stiff problems: fixed-point (functional) iteration, no Jacobian.
      NLS_.NLS = SUNNonlinSol_FixedPoint(y, 0, ctx);
      if (!NLS_.NLS) c.fail("SUNNonlinSol_FixedPoint returned NULL", t0);
      check(CVodeSetNonlinearSolver(mem_.mem, NLS_.NLS), "CVodeSetNonlinearSolver");
      check(CVodeRootInit(mem_.mem, 1, root_cb), "CVodeRootInit");
      check(CVodeSetNoInactiveRootWarn(mem_.mem), "CVodeSetNoInactiveRootWarn");
    }
    rebase();
  }
  int step(double tout, N_Vector y, double* tret) override {
    return CVode(mem_.mem, tout, y, tret, CV_ONE_STEP);
  }
  void reinit(double t, N_Vector y) override {
    check(CVodeReInit(mem_.mem, t, y), "CVodeReInit");
    rebase();
  }
  void set_stop(double t) override { check(CVodeSetStopTime(mem_.mem, t), "CVodeSetStopTime"); }
  void set_init_step(double h) override { check(CVodeSetInitStep(mem_.mem, h), "CVodeSetInitStep"); }
  double next_step() override {
    double h = 0.0;
    CVodeGetCurrentStep(mem_.mem, &h);
    return h;
  }
  double current_time() override {
    double t = std::numeric_limits<double>::quiet_NaN();
    if (mem_.mem) CVodeGetCurrentTime(mem_.mem, &t);
    return t;
  }
  std::string flag_name(int flag) override { return owned_name(CVodeGetReturnFlagName(flag)); }

 protected:
  void counters(long& nst, long& netf) override {
    CVodeGetNumSteps(mem_.mem, &nst);
    CVodeGetNumErrTestFails(mem_.mem, &netf);
  }

 private:
  // Declaration order = reverse destruction order: CVodeFree first, then the solvers.
  MatrixOwner A_;
  LinSolOwner LS_;
  NonlinSolOwner NLS_;
  CvodeOwner mem_;
};

struct TableOwner {
  ARKodeButcherTable B = nullptr;
  ~TableOwner() {
    if (B) ARKodeButcherTable_Free(B);
  }
};

/// The ERK table `id`, made safe for ARKODE 6.4's first-same-as-last shortcut.
/// ERKStep 6.4 reuses the last stage as f(t_{n+1}, y_{n+1}) (the next step's first stage, and the
/// dense output's end slope) whenever c_s = 1, without checking that the last row of A equals b
/// (llnl/sundials issue #311, fixed after 6.4). Fehlberg 13-7-8 has c_13 = 1 but is not FSAL, so
/// the next step would start from f at the 13th stage value instead of f(y_{n+1}): the 8th-order
/// solution is perturbed and the error estimate, h (41/840)(k1 + k11 - k12 - k13), picks up an
/// O(h) term that triggers cascades of error-test failures after every re-initialisation
/// (measured: 4-5 failures per chart switch). Such a table gets an appended stage with
/// c = 1, A row = b, b = d = 0: its value is exactly f(t_{n+1}, y_{n+1}), so the shortcut becomes
/// correct, the method and its embedding are unchanged, and the cost is the one evaluation a
/// correct implementation spends anyway. Tables that are genuinely FSAL (Dormand-Prince) are
/// returned unchanged.
ARKodeButcherTable fsal_safe(ARKODE_ERKTableID id) {
  TableOwner base{ARKodeButcherTable_LoadERK(id)};
  if (!base.B) return nullptr;
  const int s = base.B->stages;
  // ERKStep's test (c_s == 1 up to 1e-10) says "FSAL"; the table is if its last row is b.
  const bool treated_as_fsal = std::abs(base.B->c[s - 1] - 1.0) <= 1e-10;
  bool needs_fix = false;
  if (treated_as_fsal)
    for (int j = 0; j < s; ++j)
      if (base.B->A[s - 1][j] != base.B->b[j]) needs_fix = true;
  if (!needs_fix) return ARKodeButcherTable_Copy(base.B);
  const int n = s + 1;
  std::vector<double> c(n, 0.0), A(static_cast<std::size_t>(n * n), 0.0), b(n, 0.0), d(n, 0.0);
  for (int i = 0; i < s; ++i) {
    c[i] = base.B->c[i];
    b[i] = base.B->b[i];
    d[i] = base.B->d ? base.B->d[i] : 0.0;
    for (int j = 0; j < s; ++j) A[static_cast<std::size_t>(i * n + j)] = base.B->A[i][j];
  }
  c[s] = 1.0;
  for (int j = 0; j < s; ++j) A[static_cast<std::size_t>(s * n + j)] = base.B->b[j];
  return ARKodeButcherTable_Create(n, base.B->q, base.B->p, c.data(), A.data(), b.data(),
                                   base.B->d ? d.data() : nullptr);
}

class Erk final : public Solver {
 public:
  Erk(Core& c, SUNContext ctx, N_Vector y, double t0, double h0, bool exact_switch) : Solver(c) {
    mem_.mem = ERKStepCreate(rhs_cb, t0, y, ctx);
    if (!mem_.mem) c.fail("ERKStepCreate returned NULL", t0);
    check(ERKStepSetErrHandlerFn(mem_.mem, err_cb, &c), "ERKStepSetErrHandlerFn");
    check(ERKStepSetUserData(mem_.mem, &c), "ERKStepSetUserData");
    const ARKODE_ERKTableID id = c.m == Method::arkode_v8_expc ? ARKODE_FEHLBERG_13_7_8
                                                                : ARKODE_DORMAND_PRINCE_7_4_5;
    TableOwner table{fsal_safe(id)};
    if (!table.B) c.fail("ARKodeButcherTable_LoadERK returned NULL", t0);
    check(ERKStepSetTable(mem_.mem, table.B), "ERKStepSetTable");  // ERKStep keeps a copy
    check(ERKStepSStolerances(mem_.mem, c.o.rtol, c.o.atol), "ERKStepSStolerances");
    check(ERKStepSetMaxStep(mem_.mem, c.o.dt_max), "ERKStepSetMaxStep");
    check(ERKStepSetMinStep(mem_.mem, c.o.dt_min), "ERKStepSetMinStep");
    check(ERKStepSetMaxNumSteps(mem_.mem, 500), "ERKStepSetMaxNumSteps");
    check(ERKStepSetInitStep(mem_.mem, h0), "ERKStepSetInitStep");
    if (exact_switch) {
      // The root only has to be located, not interpolated accurately (the crossing is re-integrated
      // up to it): a cubic Hermite interpolant needs no RHS evaluations beyond the step's own,
      // where ERKStep's default degree (min(q - 1, 5)) costs 2-4 extra per step and per root
      // iteration.
      check(ERKStepSetInterpolantDegree(mem_.mem, 3), "ERKStepSetInterpolantDegree");
    }
    check(ERKStepRootInit(mem_.mem, 1, root_cb), "ERKStepRootInit");
    check(ERKStepSetNoInactiveRootWarn(mem_.mem), "ERKStepSetNoInactiveRootWarn");
    rebase();
  }
  int step(double tout, N_Vector y, double* tret) override {
    return ERKStepEvolve(mem_.mem, tout, y, tret, ARK_ONE_STEP);
  }
  void reinit(double t, N_Vector y) override {
    check(ERKStepReInit(mem_.mem, rhs_cb, t, y), "ERKStepReInit");
    rebase();
  }
  void set_stop(double t) override { check(ERKStepSetStopTime(mem_.mem, t), "ERKStepSetStopTime"); }
  void set_init_step(double h) override { check(ERKStepSetInitStep(mem_.mem, h), "ERKStepSetInitStep"); }
  double next_step() override {
    double h = 0.0;
    ERKStepGetCurrentStep(mem_.mem, &h);
    return h;
  }
  double current_time() override {
    double t = std::numeric_limits<double>::quiet_NaN();
    if (mem_.mem) ERKStepGetCurrentTime(mem_.mem, &t);
    return t;
  }
  std::string flag_name(int flag) override { return owned_name(ERKStepGetReturnFlagName(flag)); }

 protected:
  void counters(long& nst, long& netf) override {
    ERKStepGetNumSteps(mem_.mem, &nst);
    ERKStepGetNumErrTestFails(mem_.mem, &netf);
  }

 private:
  ErkOwner mem_;
};

void validate(const IntegratorOptions& o, double t0, double tf) {
  auto bad = [](const std::string& what) { throw std::invalid_argument(what); };
  if (!(o.rtol > 0.0) || !std::isfinite(o.rtol))
    bad("sim.rtol must be positive and finite (got " + fmt_short(o.rtol) + ")");
  // atol = 0 (pure relative control) is not usable here: the chart coordinates psi restart at
  // exactly 0 after every switch (and p, W often have zero components), where SUNDIALS' error
  // weight 1 / (rtol |y_i| + atol) is undefined.
  if (!(o.atol > 0.0) || !std::isfinite(o.atol))
    bad("sim.atol must be positive and finite for the SUNDIALS schemes (got " + fmt_short(o.atol) +
        "): coordinates that start at 0 need an absolute tolerance");
  if (!(o.psi_max > 0.0 && o.psi_max < so3::kPi))
    bad("sim.psi_max must lie in (0, pi) rad (got " + fmt_short(o.psi_max) + ")");
  if (!(o.dt_max > 0.0))
    bad("sim.dt_max must be positive (got " + fmt_short(o.dt_max) + ")");
  if (!(o.dt_min >= 0.0) || !(o.dt_min <= o.dt_max))
    bad("sim.dt_min must lie in [0, sim.dt_max = " + fmt_short(o.dt_max) + "] (got " +
        fmt_short(o.dt_min) + ")");
  if (!(o.dt > 0.0) || !std::isfinite(o.dt))
    bad("sim.dt (the first step of an adaptive scheme) must be positive and finite (got " +
        fmt_short(o.dt) + ")");
  if (!std::isfinite(t0) || !std::isfinite(tf) || !(tf >= t0))
    bad("the final time must be finite and not precede t0 (t0 = " + fmt_short(t0) +
        ", tf = " + fmt_short(tf) + ")");
}

}  // namespace

IntegratorStats run(Method m, const Problem& p, double t0, double tf, const IntegratorOptions& o,
                    const Extras& ex) {
  validate(o, t0, tf);
  Core c(m, p, o);
  IntegratorStats st;
  st.t_end = t0;

  const auto next_stop = [&](double t) {
    double b = tf;
    if (p.next_event) {
      const double e = p.next_event(p.ctx, t);
      if (!(e > t))
        c.fail("bad event", t, "the system's next_event(t) = " + fmt(e) + " does not lie after t");
      b = std::min(b, e);
    }
    return b;
  };

  // Coordinates of the initial state.
  Context ctx;
  Vector y(c.ny, ctx.ctx);
  double* Y = y.data();
  if (c.quat) {
    Eigen::Quaterniond q(*p.R);
    q.normalize();
    Y[0] = q.w();
    Y[1] = q.x();
    Y[2] = q.y();
    Y[3] = q.z();
  } else {
    c.Rc = *p.R;
    Y[0] = Y[1] = Y[2] = 0.0;
  }
  std::copy(p.x, p.x + p.n, Y + c.off);

  if (!p.observe(p.ctx, t0)) {
    st.stopped = true;
    return st;
  }
  if (tf == t0) return st;

  c.set_segment(next_stop(t0));
  const double h0 = std::clamp(o.dt, o.dt_min, o.dt_max);
  const bool erk = m == Method::arkode_dp5_expc || m == Method::arkode_v8_expc;
  std::unique_ptr<Solver> solver;
  if (erk)
    solver = std::make_unique<Erk>(c, ctx.ctx, y.v, t0, h0, ex.exact_erk_switch);
  else
    solver = std::make_unique<Cvode>(c, ctx.ctx, y.v, t0, h0);
  double stop = c.seg_end;
  solver->set_stop(stop);

  // Last accepted state (for the exact ERK chart switch).
  std::vector<double> y_prev(Y, Y + c.ny);
  double t_prev = t0;
  bool redoing = false;  // integrating from t_prev to a root found by the previous attempt
  double h_plan = 0.0;   // ERK: the step planned before a redo, to continue with after it
  std::size_t calls = 0;

  const auto emit = [&](double t, bool& changed) {
    *p.R = c.attitude(Y);
    std::copy(Y + c.off, Y + c.ny, p.x);
    st.t_end = t;
    if (ex.raw_observer) ex.raw_observer(t, Y, c.ny);
    changed = p.after_step ? p.after_step(p.ctx, t) : false;
    return p.observe(p.ctx, t);
  };

  for (;;) {
    double tret = t_prev;
    c.sundials_msg.clear();
    const int flag = solver->step(stop, y.v, &tret);
    if (c.pending) std::rethrow_exception(c.pending);
    if (flag < 0) {
      // tret is the last time reached (CVODE sets it; ERKStep 6.4 returns ARK_ERR_FAILURE at
      // |h| = hmin early, leaving tret and y untouched and reporting no message).
      const double t_fail = std::isfinite(tret) ? tret : t_prev;
      std::string why = c.sundials_msg;
      if (why.empty() && flag == CV_ERR_FAILURE)  // == ARK_ERR_FAILURE
        why = "the error test failed repeatedly or with |h| = hmin";
      if (flag == CV_ERR_FAILURE || flag == CV_CONV_FAILURE)  // == ARK_ERR_FAILURE, ARK_CONV_FAILURE
        why += " (sim.dt_min = " + fmt_short(o.dt_min) + " s, sim.rtol = " + fmt_short(o.rtol) +
               ", sim.atol = " + fmt_short(o.atol) + ")";
      c.fail(solver->flag_name(flag), t_fail, why);
    }
    if (++calls > ex.max_steps)
      c.fail(solver->flag_name(CV_TOO_MUCH_WORK), tret,
             "more than " + std::to_string(ex.max_steps) + " internal steps in one call");

    if (flag == CV_ROOT_RETURN && erk && ex.exact_erk_switch && !redoing) {
      // Redo the crossing step from the last accepted state, stopping at the root.
      h_plan = std::abs(solver->next_step());
      solver->harvest(st);
      std::copy(y_prev.begin(), y_prev.end(), Y);
      solver->reinit(t_prev, y.v);
      solver->set_init_step(tret - t_prev);
      stop = tret;
      solver->set_stop(stop);
      redoing = true;
      continue;
    }

    const bool recentre = flag == CV_ROOT_RETURN || (redoing && flag == CV_TSTOP_RETURN);
    const bool at_event = flag == CV_TSTOP_RETURN && !redoing;
    if (recentre) {
      c.Rc = c.Rc * so3::Exp(Vec3(Y[0], Y[1], Y[2]));
      Y[0] = Y[1] = Y[2] = 0.0;
      ++st.chart_switches;
      redoing = false;
    }
    bool changed = false;
    const bool go_on = emit(tret, changed);
    t_prev = tret;
    std::copy(Y, Y + c.ny, y_prev.begin());
    if (!go_on) {
      st.stopped = true;
      break;
    }
    if (tret >= tf) break;  // also a chart switch (root) found exactly at tf
    if (recentre || at_event || changed) {
      // A smooth continuation (chart switch, after_step) keeps the ERK step; CVODE restarts at
      // order 1 and at an event the field jumps: let SUNDIALS estimate the first step.
      double h = 0.0;
      if (erk && !at_event) h = std::abs(solver->next_step());
      if (erk && recentre && h_plan > 0.0) h = h_plan;  // the step before the (shortened) redo
      h_plan = 0.0;
      solver->harvest(st);
      c.set_segment(next_stop(tret));
      solver->reinit(tret, y.v);
      solver->set_init_step(h);
      stop = c.seg_end;
      solver->set_stop(stop);
    }
  }
  solver->harvest(st);
  st.rhs_evals = c.rhs_count;
  st.projections = c.proj_count;
  return st;
}

}  // namespace varp::sundials::detail
