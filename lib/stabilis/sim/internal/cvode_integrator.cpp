// CVODE BDF behind SegmentIntegrator: restarted at every breakpoint, since a BDF history
// across a jump in ẋ is wrong; the restart keeps the last step size as the first.
#include <cvode/cvode.h>
#include <fmt/core.h>
#include <nvector/nvector_serial.h>
#include <sundials/sundials_context.h>
#include <sunlinsol/sunlinsol_dense.h>
#include <sunmatrix/sunmatrix_dense.h>

#include <algorithm>
#include <stdexcept>

#include "stabilis/sim/internal/segment_integrator.hpp"

namespace stabilis::sim::internal {
namespace {

int Rhs(sunrealtype, N_Vector y, N_Vector ydot, void* user) {
  auto& s = *static_cast<LoopSystem*>(user);
  // Recoverable (1): CVODE retries with a smaller step.
  return s.Rhs(N_VGetArrayPointer(y), N_VGetArrayPointer(ydot)) ? 0 : 1;
}

int Jac(sunrealtype, N_Vector y, N_Vector, SUNMatrix J, void* user, N_Vector, N_Vector, N_Vector) {
  auto& s = *static_cast<LoopSystem*>(user);
  const int N = s.n() + 1;
  const double* row_major = s.JacobianRowMajor(N_VGetArrayPointer(y));
  for (int i = 0; i < N; ++i)
    for (int k = 0; k < N; ++k) SM_ELEMENT_D(J, i, k) = row_major[static_cast<size_t>(i) * N + k];
  return 0;
}

void Check(int flag, const char* what) {
  if (flag < 0) throw std::runtime_error(fmt::format("CVODE {} failed: {}", what, CVodeGetReturnFlagName(flag)));
}

class CvodeIntegrator final : public SegmentIntegrator {
 public:
  CvodeIntegrator(LoopSystem& system, double* y, const SimulationOptions& o) : max_steps_(o.max_steps) {
    const int N = system.n() + 1;
    Check(SUNContext_Create(nullptr, &ctx_), "context");
    y_ = N_VMake_Serial(N, y, ctx_);
    mem_ = CVodeCreate(CV_BDF, ctx_);
    if (!y_ || !mem_) throw std::runtime_error("CVODE setup failed");
    Check(CVodeInit(mem_, Rhs, 0.0, y_), "init");
    N_Vector abstol = N_VNew_Serial(N, ctx_);
    for (int i = 0; i < N - 1; ++i) NV_Ith_S(abstol, i) = o.atol;
    NV_Ith_S(abstol, N - 1) = o.atol * std::max(1.0, o.t_final);
    const int flag = CVodeSVtolerances(mem_, o.rtol, abstol);
    N_VDestroy(abstol);
    Check(flag, "tolerances");
    Check(CVodeSetUserData(mem_, &system), "user data");
    A_ = SUNDenseMatrix(N, N, ctx_);
    LS_ = SUNLinSol_Dense(y_, A_, ctx_);
    Check(CVodeSetLinearSolver(mem_, LS_, A_), "linear solver");
    Check(CVodeSetJacFn(mem_, Jac), "Jacobian");
    Check(CVodeSetMaxNumSteps(mem_, o.max_steps), "max steps");
  }
  ~CvodeIntegrator() override {
    if (mem_) CVodeFree(&mem_);
    if (LS_) SUNLinSolFree(LS_);
    if (A_) SUNMatDestroy(A_);
    if (y_) N_VDestroy(y_);
    if (ctx_) SUNContext_Free(&ctx_);
  }

  bool BeginSegment(double t, double end, std::string* message) override {
    if (started_) {
      Accumulate();  // CVodeReInit zeroes CVODE's counters: add them up segment by segment
      if (stats_.steps > max_steps_) {
        *message = fmt::format("more than {} steps", max_steps_);
        return false;
      }
      double h_last = 0;
      CVodeGetLastStep(mem_, &h_last);
      Check(CVodeReInit(mem_, t, y_), "reinit");
      last_ = {};
      if (h_last > 0) Check(CVodeSetInitStep(mem_, std::min(h_last, end - t)), "initial step");
    }
    started_ = true;
    Check(CVodeSetStopTime(mem_, end), "stop time");
    return true;
  }

  bool AdvanceTo(double tout, double* t_reached, std::string* message) override {
    const int flag = CVode(mem_, tout, y_, t_reached, CV_NORMAL);
    if (flag < 0) {
      *message = fmt::format("CVODE stopped at t = {:.6g} s: {}", *t_reached, CVodeGetReturnFlagName(flag));
      return false;
    }
    return true;
  }

  void AddStats(SimulationStats* stats) override {
    Accumulate();
    stats->steps += stats_.steps;
    stats->rhs_evaluations += stats_.rhs_evaluations;
    stats->jacobian_evaluations += stats_.jacobian_evaluations;
    stats->error_test_failures += stats_.error_test_failures;
    stats_ = {};
  }

 private:
  void Accumulate() {
    long nst = 0, nfe = 0, nje = 0, netf = 0;
    CVodeGetNumSteps(mem_, &nst);
    CVodeGetNumRhsEvals(mem_, &nfe);
    CVodeGetNumJacEvals(mem_, &nje);
    CVodeGetNumErrTestFails(mem_, &netf);
    stats_.steps += nst - last_.steps;
    stats_.rhs_evaluations += nfe - last_.rhs_evaluations;
    stats_.jacobian_evaluations += nje - last_.jacobian_evaluations;
    stats_.error_test_failures += netf - last_.error_test_failures;
    last_ = {nst, nfe, nje, netf, 0};
  }

  long max_steps_;
  bool started_ = false;
  SimulationStats stats_, last_;  // last_: CVODE's counters at the last Accumulate (since ReInit)
  SUNContext ctx_ = nullptr;
  N_Vector y_ = nullptr;
  SUNMatrix A_ = nullptr;
  SUNLinearSolver LS_ = nullptr;
  void* mem_ = nullptr;
};

}  // namespace

std::unique_ptr<SegmentIntegrator> MakeCvodeIntegrator(LoopSystem& system, double* y, const SimulationOptions& o) {
  return std::make_unique<CvodeIntegrator>(system, y, o);
}

}  // namespace stabilis::sim::internal
