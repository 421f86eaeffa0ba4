// Built with -fno-exceptions -fno-rtti and nothing but the runtime headers (tests/CMakeLists):
// the runtime must compile and work the way a microcontroller build uses it. Exit 0 on success.
#include "fold_model.hpp"
#include "stabilis/runtime/runtime.hpp"

namespace rt = stabilis::runtime;
using stabilis::runtime::test_models::FoldModel;


int main() {
  rt::StateFeedbackParams<3, 3> p{};
  for (int i = 0; i < 3; ++i) {
    p.K[i][i] = 1.0 + i;
    p.u_min[i] = -10;
    p.u_max[i] = 10;
    p.rate_limit[i] = rt::kUnlimited;
  }
  rt::StateFeedback<3, 3> c(p);
  double x[3] = {1, 2, 3}, u[3];
  if (c.update(x, u) != rt::kFaultNone) return 1;
  if (u[0] != -1 || u[1] != -4 || u[2] != -9) return 2;
  x[1] = __builtin_nan("");
  if (c.update(x, u) != rt::kFaultNonFiniteInput || u[1] != -4) return 3;
  rt::PIParams pi;
  pi.kp = 1;
  pi.ki = 1;
  pi.sample_period = 0.01;
  rt::PIController loop(pi);
  if (loop.update(1, 0) != 1) return 4;
  const double A[1][2] = {{3, -4}}, B[1] = {0}, v[1] = {0};
  rt::HomotopyLawOutput<1> out;
  if (rt::HomotopyLaw<1>(A, B, v, 1.0, out) != rt::kFaultNone) return 5;
  if (!(out.tau[0] > 0)) return 6;
  rt::HomotopyControllerParams<FoldModel> hp{1.0, {1.0}, {10.0}, 1e-3, 2.0};
  rt::HomotopyController<FoldModel> homotopy(hp);
  double xf[1] = {1}, uf[1];
  for (int k = 0; k < 5000; ++k) {  // through the fold x = 1/sqrt(3) to lambda = 1
    if (homotopy.update(xf, uf) != rt::kFaultNone) return 7;
    xf[0] += uf[0] * 1e-3;
  }
  return homotopy.mode() == rt::HomotopyMode::kPlain && homotopy.lambda() == 1.0 ? 0 : 8;
}
