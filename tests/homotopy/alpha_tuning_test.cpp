// α tuning (alpha_tuning.hpp): the fastest arrival at λ = 1 subject to |u| ≤ u_max.
#include "stabilis/homotopy/alpha_tuning.hpp"

#include <gtest/gtest.h>

#include <iostream>

#include "homotopy_fixtures.hpp"
#include "stabilis/homotopy/homotopy_problem.hpp"

namespace stabilis::homotopy {
namespace {

struct Fold {
  HomotopyProblem problem =
      LoadHomotopyProblem(model::ReadPlantSpec(testing::ProblemPath("fold_scalar")));
  HomotopySimulator simulator{problem.model, problem.fl, problem.settings.y_ref};
  HomotopyRunOptions options = RunOptionsFromSpec(problem);
};

TEST(AlphaTuning, FoldPicksTheFastestAlphaWithinTheInputBound) {
  Fold fold;
  AlphaTuningOptions topt;
  topt.alpha_min = 0.1;
  topt.alpha_max = 100;
  topt.curve_points = 7;
  const AlphaTuningResult r = TuneAlpha(fold.simulator, fold.options, topt);
  ASSERT_TRUE(r.ok) << r.message;
  std::cout << "[measured] fold alpha curve:\n";
  for (const AlphaSample& s : r.curve) {
    std::cout << "  alpha " << s.alpha << (s.refinement ? " (NLopt)" : "") << ": "
              << (s.arrived ? std::to_string(s.t_arrival) : std::string("never")) << " s, max|u| "
              << s.max_abs_u << (s.feasible ? "" : "  infeasible") << "\n";
  }
  std::cout << "[measured] " << r.message << " (" << r.evaluations << " simulations)\n";
  EXPECT_LE(r.best.max_u_ratio, 1.0);
  EXPECT_TRUE(r.best.arrived);
  // Every feasible evaluation is slower, and the curve has infeasible α above the optimum.
  bool infeasible_above = false;
  for (const AlphaSample& s : r.curve) {
    if (s.feasible) {
      EXPECT_GE(s.t_arrival, r.best.t_arrival);
    }
    if (s.alpha > r.alpha_best && !s.feasible) infeasible_above = true;
  }
  EXPECT_TRUE(infeasible_above);
  // The bound is active at the optimum: |u| ≈ α |τ_u| with no drift, so max |u| ≈ u_max.
  EXPECT_GT(r.best.max_u_ratio, 0.95);
  EXPECT_GT(r.evaluations, topt.curve_points);  // the refinement ran
}

TEST(AlphaTuning, ReportsWhenNoAlphaSatisfiesTheBound) {
  Fold fold;
  fold.options.u_max = Eigen::VectorXd::Constant(1, 1e-3);
  AlphaTuningOptions topt;
  topt.alpha_min = 0.05;
  topt.alpha_max = 5;
  topt.curve_points = 3;
  const AlphaTuningResult r = TuneAlpha(fold.simulator, fold.options, topt);
  EXPECT_FALSE(r.ok);
  EXPECT_NE(r.message.find("no alpha"), std::string::npos) << r.message;
  EXPECT_EQ(r.curve.size(), 3u);
}

TEST(AlphaTuning, KeepsAlphaTimesTsBelowTheRuntimesBound) {
  // Ts = 0.05 s caps α at 0.99/Ts = 19.8 < alpha_max = 100: every run, NLopt's too, stays below,
  // and the largest sample sits on the cap. A range entirely above the cap is refused.
  Fold fold;
  AlphaTuningOptions topt;
  topt.alpha_min = 0.1;
  topt.alpha_max = 100;
  topt.curve_points = 5;
  topt.max_evaluations = 5;
  topt.sample_period = 0.05;
  const AlphaTuningResult r = TuneAlpha(fold.simulator, fold.options, topt);
  ASSERT_FALSE(r.curve.empty());
  for (const AlphaSample& s : r.curve) EXPECT_LE(s.alpha * topt.sample_period, 0.99 * (1 + 1e-12)) << s.alpha;
  EXPECT_NEAR(r.curve.back().alpha, 0.99 / 0.05, 1e-9);
  topt.alpha_min = 30;
  EXPECT_THROW(TuneAlpha(fold.simulator, fold.options, topt), std::invalid_argument);
}

TEST(AlphaTuning, RejectsABadRange) {
  Fold fold;
  AlphaTuningOptions topt;
  topt.alpha_min = 2;
  topt.alpha_max = 1;
  EXPECT_THROW(TuneAlpha(fold.simulator, fold.options, topt), std::invalid_argument);
}

}  // namespace
}  // namespace stabilis::homotopy
