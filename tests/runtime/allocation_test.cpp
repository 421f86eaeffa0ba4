// The runtime allocates nothing while it controls: every global operator new of this test
// binary is counted, and update() must not move the count (STYLE.md habit 8).
#include <gtest/gtest.h>

#include "common/allocation_counter.hpp"

#include <atomic>
#include <cmath>
#include <limits>
#include <cstdlib>
#include <new>

#include "runtime/fold_model.hpp"
#include "stabilis/runtime/runtime.hpp"

namespace stabilis::runtime {
namespace {

TEST(RuntimeAllocations, UpdateNeverAllocates) {
  StateFeedbackParams<6, 3> p{};
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 6; ++j) p.K[i][j] = 0.1 * (i + 1) * (j + 1);
    p.u_min[i] = -1;
    p.u_max[i] = 1;
    p.rate_limit[i] = 100;
  }
  p.sample_period = 0.001;
  StateFeedback<6, 3> feedback(p);
  PIParams pi;
  pi.kp = 1;
  pi.ki = 10;
  pi.kt = 10;
  pi.sample_period = 0.001;
  PIController loop(pi);
  double x[6] = {0.1, -0.2, 0.3, 1e308, 0, 0}, u[3];
  const double A[2][3] = {{1, 2, 0.5}, {0, 1, -1}}, B[2] = {0.1, 0.2}, v[2] = {1, -1};
  HomotopyLawOutput<2> w{};

  const long before = g_allocations.load();
  double sink = 0;
  for (int k = 0; k < 10000; ++k) {
    x[0] = 0.001 * k;
    x[3] = (k % 7 == 0) ? std::numeric_limits<double>::quiet_NaN() : 0.5;
    feedback.update(x, u);
    sink += u[0] + loop.update(1.0, 0.001 * k);
    HomotopyLaw<2>(A, B, v, 2.0, w);
    sink += w.w[0];
  }
  EXPECT_EQ(g_allocations.load() - before, 0);
  EXPECT_TRUE(std::isfinite(sink));
}

using test_models::FoldModel;

TEST(RuntimeAllocations, HomotopyControllerNeverAllocates) {
  HomotopyController<FoldModel> controller({1.0, {1.0}, {10.0}, 1e-3, 2.0});
  const long before = g_allocations.load();
  double x[1] = {1}, u[1];
  for (int k = 0; k < 10000; ++k) {  // through the fold, the landing and plain FL
    double measured[1] = {k % 97 == 0 ? std::numeric_limits<double>::quiet_NaN() : x[0]};
    controller.update(measured, u);
    x[0] += u[0] * 1e-3;
  }
  EXPECT_EQ(g_allocations.load() - before, 0);
  EXPECT_EQ(controller.mode(), HomotopyMode::kPlain);
}

}  // namespace
}  // namespace stabilis::runtime
