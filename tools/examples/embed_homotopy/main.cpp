// The homotopy-continuation controller as firmware would run it: the generated model
// functions and parameters (fold_scalar.hpp, from `stabilis export problems/fold_scalar.yaml
// --format cpp-header`) and the runtime library, nothing else. The plant is the fold of
// Borisevich & Schullerus Sec. 2, x' = u, y = x(x^2 - 1) + 1, x(0) = 1, integrated exactly
// under the zero-order hold (x += u Ts). Plain feedback linearization divides by zero at
// x = 1/sqrt(3); the homotopy law passes it, lambda lands on 1 and y -> 0 at the real root
// x = -1.3247... At sample 500 the measurement is NaN: the command must be held and
// kFaultNonFiniteInput raised. Exit 0 when all of that holds.
#include <cmath>
#include <cstdio>
#include <cstring>

#include "fold_scalar.hpp"

namespace fold = stabilis_generated::fold_scalar;
namespace rt = stabilis::runtime;

int main() {
  static fold::Controller controller(fold::kParams);  // static storage, no heap
  const double Ts = fold::kParams.sample_period;
  double x = fold::kX0[0];
  long t_arrival = -1;
  int failures = 0;
  for (long k = 0; k * Ts < 20; ++k) {
    const double held = controller.command()[0];
    double measured[1] = {k == 500 ? std::nan("") : x}, u[1];
    const unsigned faults = controller.update(measured, u);
    if (k == 500) {
      if (faults != rt::kFaultNonFiniteInput || std::memcmp(&u[0], &held, sizeof held) != 0) {
        std::fprintf(stderr, "NaN measurement: faults %u, u %.17g, held %.17g\n", faults, u[0],
                     held);
        ++failures;
      }
    } else if (faults != rt::kFaultNone) {
      std::fprintf(stderr, "t = %.3f: faults %u\n", k * Ts, faults);
      ++failures;
    }
    if (t_arrival < 0 && controller.arrivals() > 0) t_arrival = k;
    x += u[0] * Ts;
  }
  double y[1];
  fold::Model::OutputError(&x, y);
  const double root = -1.324717957244746;
  std::printf("fold: lambda = %.17g (%s) at t = %.3f s, x = %.15f, |x - root| = %.3g, y = %.3g\n",
              controller.lambda(), rt::HomotopyModeToString(controller.mode()), t_arrival * Ts, x,
              std::fabs(x - root), y[0]);
  if (controller.lambda() != 1.0 || controller.mode() != rt::HomotopyMode::kPlain) ++failures;
  if (!(std::fabs(x - root) <= 1e-6)) ++failures;
  return failures == 0 ? 0 : 1;
}
