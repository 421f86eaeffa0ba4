// CVODE BDF for an OdeSystem (cvode_integrator.hpp); behind SegmentIntegrator it restarts at
// every breakpoint, since a BDF history across a jump in ẋ is wrong, and keeps the last step
// size as the first.
#include "stabilis/sim/internal/cvode_integrator.hpp"

#include <cvode/cvode.h>
#include <fmt/core.h>
#include <nvector/nvector_serial.h>
#include <sundials/sundials_context.h>
#include <sunlinsol/sunlinsol_dense.h>
#include <sunmatrix/sunmatrix_dense.h>

#include <algorithm>
#include <cstdlib>
#include <stdexcept>

#include "stabilis/model/error.hpp"

namespace stabilis::sim::internal {

// What CVODE has to say, kept instead of printed ("[CVODE ERROR] ..." on stderr would reach a
// user as raw solver output): errors for the failure message, warnings counted. (Outside the
// anonymous namespace: CvodeIntegrator::Sundials holds one.)
struct CvodeMessages {
  std::string last_error;
  long warnings = 0;
  std::string first_warning;
};

namespace {

int CvodeOdeRhs(sunrealtype t, N_Vector y, N_Vector ydot, void* user) {
  auto& system = *static_cast<OdeSystem*>(user);
  // Recoverable (1): CVODE retries with a smaller step.
  return system.Rhs(t, N_VGetArrayPointer(y), N_VGetArrayPointer(ydot)) ? 0 : 1;
}

int CvodeOdeJacobian(sunrealtype t, N_Vector y, N_Vector, SUNMatrix J, void* user, N_Vector,
                     N_Vector, N_Vector) {
  static_cast<OdeSystem*>(user)->Jacobian(t, N_VGetArrayPointer(y), SM_DATA_D(J));  // column-major
  return 0;
}

int CvodeOdeRoots(sunrealtype t, N_Vector y, sunrealtype* g, void* user) {
  return static_cast<OdeSystem*>(user)->Roots(t, N_VGetArrayPointer(y), g) ? 0 : -1;
}

void CvodeErrorHandler(int error_code, const char* module, const char* function, char* msg, void* user) {
  auto& messages = *static_cast<CvodeMessages*>(user);
  const std::string text = fmt::format("{} ({} in {})", msg ? msg : "", function ? function : "?", module ? module : "?");
  if (error_code == CV_WARNING) {
    if (messages.warnings++ == 0) messages.first_warning = text;
  } else {
    messages.last_error = text;
  }
}

// CVODE's name of a return flag ("CV_TOO_MUCH_WORK"); SUNDIALS allocates it with malloc and the
// caller frees it.
std::string CvodeFlagName(int flag) {
  char* name = CVodeGetReturnFlagName(flag);
  std::string text = name ? name : "unknown flag";
  std::free(name);
  return text;
}

void CvodeCheck(int flag, const char* what) {
  if (flag < 0)
    throw std::runtime_error(
        fmt::format("CVODE {} failed: {}", what, CvodeFlagName(flag)));
}

}  // namespace

struct CvodeIntegrator::Sundials {
  CvodeMessages messages;
  SUNContext ctx = nullptr;
  N_Vector y = nullptr;
  SUNMatrix A = nullptr;
  SUNLinearSolver LS = nullptr;
  void* mem = nullptr;
  ~Sundials() {
    if (mem) CVodeFree(&mem);
    if (LS) SUNLinSolFree(LS);
    if (A) SUNMatDestroy(A);
    if (y) N_VDestroy(y);
    if (ctx) SUNContext_Free(&ctx);
  }
};

CvodeIntegrator::CvodeIntegrator(OdeSystem& system, double* y, double t0, const CvodeOptions& o)
    : system_(system),
      max_steps_(o.max_steps),
      time_unit_(o.time_unit),
      t_(t0),
      sun_(std::make_unique<Sundials>()) {
  const int N = system.dimension();
  if (o.atol.size() != 1 && static_cast<int>(o.atol.size()) != N) {
    throw PreconditionError(
        fmt::format("CvodeIntegrator: atol has {} values, expected 1 or N = {}", o.atol.size(), N));
  }
  Sundials& s = *sun_;
  CvodeCheck(SUNContext_Create(nullptr, &s.ctx), "context");
  s.y = N_VMake_Serial(N, y, s.ctx);
  s.mem = CVodeCreate(CV_BDF, s.ctx);
  if (s.mem) CVodeSetErrHandlerFn(s.mem, CvodeErrorHandler, &s.messages);
  if (!s.y || !s.mem) throw std::runtime_error("CVODE setup failed");
  CvodeCheck(CVodeInit(s.mem, CvodeOdeRhs, t0, s.y), "init");
  if (o.atol.size() == 1) {
    CvodeCheck(CVodeSStolerances(s.mem, o.rtol, o.atol[0]), "tolerances");
  } else {
    N_Vector abstol = N_VNew_Serial(N, s.ctx);
    for (int i = 0; i < N; ++i) NV_Ith_S(abstol, i) = o.atol[static_cast<size_t>(i)];
    const int flag = CVodeSVtolerances(s.mem, o.rtol, abstol);
    N_VDestroy(abstol);
    CvodeCheck(flag, "tolerances");
  }
  CvodeCheck(CVodeSetUserData(s.mem, &system_), "user data");
  s.A = SUNDenseMatrix(N, N, s.ctx);
  s.LS = SUNLinSol_Dense(s.y, s.A, s.ctx);
  CvodeCheck(CVodeSetLinearSolver(s.mem, s.LS, s.A), "linear solver");
  if (system.has_jacobian()) CvodeCheck(CVodeSetJacFn(s.mem, CvodeOdeJacobian), "Jacobian");
  CvodeCheck(CVodeSetMaxNumSteps(s.mem, o.max_steps), "max steps");
  SetRoots();
}

CvodeIntegrator::~CvodeIntegrator() = default;

void CvodeIntegrator::SetRoots() {
  const int count = system_.num_roots();
  if (count == 0 && num_roots_ == 0) return;
  num_roots_ = count;
  CvodeCheck(CVodeRootInit(sun_->mem, count, CvodeOdeRoots), "root init");
  if (count == 0) return;
  std::vector<int> direction(static_cast<size_t>(count), 0);
  system_.RootDirections(direction.data());
  CvodeCheck(CVodeSetRootDirection(sun_->mem, direction.data()), "root direction");
}

bool CvodeIntegrator::BeginSegment(double t, double end, std::string* message) {
  if (started_) {
    const double h_last = last_step();
    if (!Restart(t, h_last > 0 ? std::min(h_last, end - t) : 0.0, message)) return false;
  }
  started_ = true;
  SetStopTime(end);
  return true;
}

bool CvodeIntegrator::Restart(double t, double first_step, std::string* message) {
  Accumulate();  // CVodeReInit zeroes CVODE's counters: add them up segment by segment
  if (stats_.steps > max_steps_) {
    *message = fmt::format("more than {} steps by t = {:.9g} {}", max_steps_, t, time_unit_);
    return false;
  }
  CvodeCheck(CVodeReInit(sun_->mem, t, sun_->y), "reinit");
  last_ = {};
  t_ = t;
  SetRoots();
  if (first_step > 0) CvodeCheck(CVodeSetInitStep(sun_->mem, first_step), "initial step");
  return true;
}

void CvodeIntegrator::SetStopTime(double end) {
  CvodeCheck(CVodeSetStopTime(sun_->mem, end), "stop time");
}

double CvodeIntegrator::last_step() const {
  double h = 0;
  CVodeGetLastStep(sun_->mem, &h);
  return h;
}

AdvanceResult CvodeIntegrator::AdvanceTo(double tout) {
  AdvanceResult r;
  r.t = t_;
  const int flag = CVode(sun_->mem, tout, sun_->y, &r.t, CV_NORMAL);
  t_ = r.t;
  if (flag < 0) {
    r.status = AdvanceResult::Status::kFailed;
    r.message =
        fmt::format("CVODE stopped at t = {:.9g} {}: {}", r.t, time_unit_, CvodeFlagName(flag));
    if (!sun_->messages.last_error.empty()) r.message += ": " + sun_->messages.last_error;
  } else if (flag == CV_ROOT_RETURN) {
    r.status = AdvanceResult::Status::kRoot;
    r.roots.assign(static_cast<size_t>(num_roots_), 0);
    CVodeGetRootInfo(sun_->mem, r.roots.data());
  }
  return r;
}

void CvodeIntegrator::AddStats(SimulationStats* stats) {
  Accumulate();
  stats->steps += stats_.steps;
  stats->rhs_evaluations += stats_.rhs_evaluations;
  stats->jacobian_evaluations += stats_.jacobian_evaluations;
  stats->error_test_failures += stats_.error_test_failures;
  if (stats->solver_warnings == 0) stats->first_solver_warning = sun_->messages.first_warning;
  stats->solver_warnings += sun_->messages.warnings;
  sun_->messages.warnings = 0;
  sun_->messages.first_warning.clear();
  stats_ = {};
}

void CvodeIntegrator::Accumulate() {
  long nst = 0, nfe = 0, nje = 0, netf = 0;
  CVodeGetNumSteps(sun_->mem, &nst);
  CVodeGetNumRhsEvals(sun_->mem, &nfe);
  CVodeGetNumJacEvals(sun_->mem, &nje);
  CVodeGetNumErrTestFails(sun_->mem, &netf);
  stats_.steps += nst - last_.steps;
  stats_.rhs_evaluations += nfe - last_.rhs_evaluations;
  stats_.jacobian_evaluations += nje - last_.jacobian_evaluations;
  stats_.error_test_failures += netf - last_.error_test_failures;
  last_ = {};
  last_.steps = nst;
  last_.rhs_evaluations = nfe;
  last_.jacobian_evaluations = nje;
  last_.error_test_failures = netf;
}

std::unique_ptr<SegmentIntegrator> MakeCvodeIntegrator(LoopSystem& system, double* y,
                                                       const SimulationOptions& o) {
  CvodeOptions options;
  options.rtol = o.rtol;
  options.atol.assign(static_cast<size_t>(system.n() + 1), o.atol);
  options.atol.back() = o.atol * std::max(1.0, o.t_final);  // q = ∫‖x − x*‖² grows with T
  options.max_steps = o.max_steps;
  options.time_unit = o.time_unit;
  return std::make_unique<CvodeIntegrator>(system, y, 0.0, options);
}

}  // namespace stabilis::sim::internal
