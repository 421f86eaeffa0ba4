// The homotopy-continuation controller as firmware would run it: the generated model
// functions and parameters (fold_scalar.hpp, mimo_example.hpp, induction_motor.hpp, from
// `stabilis export problems/NAME.yaml --format cpp-header --sample-period 1e-4`) and the
// runtime library, nothing else. The plants are the examples of Borisevich & Schullerus:
//   fold  x' = u, y = x(x^2 - 1) + 1, x(0) = 1 (Sec. 2), integrated exactly under the
//         zero-order hold (x += u Ts). Plain feedback linearization divides by zero at
//         x = 1/sqrt(3); the homotopy law passes it, lambda lands on 1 and y -> 0 at the real
//         root x = -1.3247... At sample 5000 the measurement is NaN: the command must be held
//         and kFaultNonFiniteInput raised.
//   MIMO  eq. (20), x1' = u1 + x2^3, x2' = u2 + x1^3, x(0) = (1, 1), alpha = 20, P gain 100,
//         integrated by RK4 (4 steps per sample) with the command held: y -> 0, lambda = 1.
//   motor the reduced model (24)-(27) (r_max = 2): one fault-free step from x(0), to show
//         the r = 2 export compiles and runs in this build.
// Exit 0 when all of that holds.
#include <cmath>
#include <cstdio>
#include <cstring>

#include "fold_scalar.hpp"
#include "induction_motor.hpp"
#include "mimo_example.hpp"

namespace fold = stabilis_generated::fold_scalar;
namespace mimo = stabilis_generated::mimo_example;
namespace motor = stabilis_generated::induction_motor;
namespace rt = stabilis::runtime;

namespace {

int RunFold() {
  static fold::Controller controller(fold::kParams);  // static storage, no heap
  const double Ts = fold::kParams.sample_period;
  double x = fold::kX0[0];
  long k_arrival = -1;
  int failures = 0;
  for (long k = 0; k * Ts < 20; ++k) {
    const double held = controller.command()[0];
    double measured[1] = {k == 5000 ? std::nan("") : x}, u[1];
    const unsigned faults = controller.update(measured, u);
    if (k == 5000) {
      if (faults != rt::kFaultNonFiniteInput || std::memcmp(&u[0], &held, sizeof held) != 0) {
        std::fprintf(stderr, "NaN measurement: faults %u, u %.17g, held %.17g\n", faults, u[0],
                     held);
        ++failures;
      }
    } else if (faults != rt::kFaultNone) {
      std::fprintf(stderr, "fold t = %.4f: faults %u\n", k * Ts, faults);
      ++failures;
    }
    if (k_arrival < 0 && controller.arrivals() > 0) k_arrival = k;
    x += u[0] * Ts;
  }
  double y[1];
  fold::Model::OutputError(&x, y);
  const double root = -1.324717957244746;
  std::printf("fold: lambda = %.17g (%s) from t = %.4f s, x = %.15f, |x - root| = %.3g, y = %.3g\n",
              controller.lambda(), rt::HomotopyModeToString(controller.mode()), k_arrival * Ts, x,
              std::fabs(x - root), y[0]);
  if (controller.lambda() != 1.0 || controller.mode() != rt::HomotopyMode::kPlain) ++failures;
  if (!(std::fabs(x - root) <= 1e-6)) ++failures;
  return failures;
}

void MimoRate(const double (&x)[2], const double (&u)[2], double (&xdot)[2]) {
  xdot[0] = u[0] + x[1] * x[1] * x[1];
  xdot[1] = u[1] + x[0] * x[0] * x[0];
}

int RunMimo() {
  static mimo::Controller controller(mimo::kParams);
  const double Ts = mimo::kParams.sample_period;
  double x[2] = {mimo::kX0[0], mimo::kX0[1]};
  int failures = 0;
  for (long k = 0; k * Ts < 2; ++k) {
    double u[2];
    if (const unsigned faults = controller.update(x, u); faults != rt::kFaultNone) {
      std::fprintf(stderr, "mimo t = %.4f: faults %u\n", k * Ts, faults);
      ++failures;
    }
    const double h = Ts / 4;
    for (int s = 0; s < 4; ++s) {  // RK4 with the command held
      double k1[2], k2[2], k3[2], k4[2], t[2];
      MimoRate(x, u, k1);
      for (int i = 0; i < 2; ++i) t[i] = x[i] + h / 2 * k1[i];
      MimoRate(t, u, k2);
      for (int i = 0; i < 2; ++i) t[i] = x[i] + h / 2 * k2[i];
      MimoRate(t, u, k3);
      for (int i = 0; i < 2; ++i) t[i] = x[i] + h * k3[i];
      MimoRate(t, u, k4);
      for (int i = 0; i < 2; ++i) x[i] += h / 6 * (k1[i] + 2 * k2[i] + 2 * k3[i] + k4[i]);
    }
  }
  double e[2];
  mimo::Model::OutputError(x, e);
  std::printf("mimo: lambda = %.17g (%s), x = (%.9f, %.9f), y = (%.3g, %.3g)\n",
              controller.lambda(), rt::HomotopyModeToString(controller.mode()), x[0], x[1], e[0],
              e[1]);
  if (controller.lambda() != 1.0 || controller.mode() != rt::HomotopyMode::kPlain) ++failures;
  if (!(std::fabs(e[0]) <= 1e-6 && std::fabs(e[1]) <= 1e-6)) ++failures;
  return failures;
}

int StepMotor() {
  static motor::Controller controller(motor::kParams);
  double x[motor::Model::kStates], u[motor::Model::kInputs];
  for (int i = 0; i < motor::Model::kStates; ++i) x[i] = motor::kX0[i];
  const unsigned faults = controller.update(x, u);
  std::printf("motor: one step from x(0): faults %u, u = (%.6g, %.6g), lambda'' = %.6g\n", faults,
              u[0], u[1], controller.command()[motor::Model::kInputs]);
  return faults == rt::kFaultNone && std::isfinite(u[0]) && std::isfinite(u[1]) ? 0 : 1;
}

}  // namespace

int main() {
  const int failures = RunFold() + RunMimo() + StepMotor();
  return failures == 0 ? 0 : 1;
}
