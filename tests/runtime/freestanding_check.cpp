// Built with -fno-exceptions -fno-rtti and nothing but the runtime headers (tests/CMakeLists):
// the runtime must compile and work the way a microcontroller build uses it. Exit 0 on success.
#include "fold_model.hpp"
#include "stabilis/runtime/runtime.hpp"

namespace rt = stabilis::runtime;
using stabilis::runtime::test_models::FoldModel;

// ẋ₁ = −x₁ + 2u (an inner state with gain 2), x₀ any: f_I = −x₁, g_I = 2.
struct InnerModel {
  static constexpr int kStates = 2, kInputs = 1;
  static void Evaluate(const double* x, double* out) {
    out[0] = -x[1];
    out[1] = 2;
  }
};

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
  const double far[3] = {100, 0, 0};  // u0 = −100 clipped to −10: the bit says which input
  if (c.update(far, u) != rt::kFaultSaturated || c.saturated_inputs() != rt::InputBit(0) ||
      c.saturated_samples() != 1)
    return 11;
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
  if (homotopy.mode() != rt::HomotopyMode::kPlain || homotopy.lambda() != 1.0) return 8;
  const rt::BasicCascadeInnerParams<1> ip{1, 2, {1}, {3.0}, {0.0}, 1e-3};
  rt::CascadeInnerLoop<InnerModel> inner(ip);
  const double r[1] = {1}, xi[2] = {0, 0.5};
  double ui[1];
  if (inner.update(r, xi, ui) != rt::kFaultNone) return 9;
  return ui[0] == (3.0 * 0.5 + 0.5) / 2 ? 0 : 10;  // ν = 3·(1 − 0.5), u = (ν − (−0.5))/2
}
