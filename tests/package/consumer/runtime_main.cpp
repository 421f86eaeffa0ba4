#include <stabilis/runtime/runtime.hpp>

int main() {
  stabilis::runtime::StateFeedbackParams<2, 1> p{};
  p.K[0][0] = 3;
  p.K[0][1] = 1;
  p.u_min[0] = -1;
  p.u_max[0] = 1;
  p.rate_limit[0] = stabilis::runtime::kUnlimited;
  stabilis::runtime::StateFeedback<2, 1> c(p);
  double x[2] = {0.1, 0.2}, u[1];
  c.update(x, u);
  return u[0] == -0.5 ? 0 : 1;
}
