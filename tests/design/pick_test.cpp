// Tests for automatic gain picking (lib/stabilis/design/pick.hpp).
#include "stabilis/design/pick.hpp"
#include "stabilis/linalg/dense.hpp"

#include <cmath>

#include <gtest/gtest.h>

#include "common/paper_plants.hpp"

#include "stabilis/model/error.hpp"

namespace stabilis::design {
namespace {

using testing_data::FuelCell;
using testing_data::FuelCellMask;
using testing_data::Manipulator;
using testing_data::ManipulatorMask;
using testing_data::PaperFuelCellK;
using testing_data::PaperManipulatorK;

double Abscissa(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B, const Eigen::MatrixXd& K) {
  return Eigen::EigenSolver<Eigen::MatrixXd>(A - B * K, false).eigenvalues().real().maxCoeff();
}

// Independent check of every bound the result claims to respect.
void ExpectWithinBounds(const PickResult& r, const GainMask& mask, const PickOptions& o) {
  EXPECT_TRUE(r.bounds_respected) << r.message;
  EXPECT_TRUE(RespectsMask(r.K, mask));
  const Eigen::VectorXd x = PackFree(r.K, mask);
  EXPECT_GE(x.minCoeff(), o.gain_lower);
  EXPECT_LE(x.maxCoeff(), o.gain_upper);
  if (o.input_limits.has_value()) {
    for (Eigen::Index i = 0; i < r.K.rows(); ++i) {
      EXPECT_LE(o.state_radius * r.K.row(i).norm(), (*o.input_limits)(i));
    }
  }
}

TEST(PickTest, ObjectiveNamesRoundTrip) {
  for (PickObjective o : {PickObjective::kMaxDecay, PickObjective::kMinGainNorm, PickObjective::kMaxDampingFloor}) {
    PickObjective back = PickObjective::kMaxDecay;
    EXPECT_TRUE(StringToPickObjective(PickObjectiveToString(o), &back));
    EXPECT_EQ(back, o);
  }
  PickObjective untouched = PickObjective::kMinGainNorm;
  EXPECT_FALSE(StringToPickObjective("fastest", &untouched));
  EXPECT_EQ(untouched, PickObjective::kMinGainNorm);
}

TEST(PickTest, FuelCellMaxDecayReachesTheBoxOptimum) {
  Eigen::MatrixXd A, B;
  FuelCell(&A, &B);
  PickOptions o;
  o.gain_lower = 0;
  o.gain_upper = 20;
  const Eigen::MatrixXd K0 = Eigen::Vector3d(1, 2, 10).asDiagonal();
  const PickResult r = PickGains(A, B, FuelCellMask(), K0, o);
  EXPECT_TRUE(r.feasible_before);
  EXPECT_TRUE(r.improved) << r.message;
  EXPECT_GT(r.objective_after, r.objective_before);
  ExpectWithinBounds(r, FuelCellMask(), o);
  // Poles −B_ii k_i: the slowest, −B_33 k_3, is best at k_3 = 20.
  EXPECT_NEAR(r.objective_after, 20 * B(2, 2), 1e-6 * 20 * B(2, 2));
  EXPECT_NEAR(r.objective_after, -Abscissa(A, B, r.K), 1e-12 * r.objective_after);
  EXPECT_NEAR(r.objective_before, -Abscissa(A, B, K0), 1e-12 * r.objective_before);
  EXPECT_LE(r.evaluations, o.max_evaluations);
  EXPECT_NE(r.optimizer.find("ISRES"), std::string::npos);
  EXPECT_NE(r.optimizer.find("COBYLA"), std::string::npos);
}

TEST(PickTest, FuelCellInputLimitsBind) {
  Eigen::MatrixXd A, B;
  FuelCell(&A, &B);
  PickOptions o;
  o.gain_lower = 0;
  o.gain_upper = 20;
  o.input_limits = Eigen::Vector3d(50, 50, 60);
  o.state_radius = 5;  // the paper's ‖x0‖ scale: x0 = (5, 5, 5)
  const PickResult r = PickGains(A, B, FuelCellMask(), Eigen::MatrixXd(Eigen::Vector3d(1, 2, 10).asDiagonal()), o);
  EXPECT_TRUE(r.improved) << r.message;
  ExpectWithinBounds(r, FuelCellMask(), o);
  // |k_3| · 5 ≤ 60 caps the slowest pole at −12 B_33.
  EXPECT_NEAR(r.objective_after, 12 * B(2, 2), 1e-6 * 12 * B(2, 2));
}

TEST(PickTest, ManipulatorMaxDecayFindsCriticalDamping) {
  Eigen::MatrixXd A, B;
  Manipulator(&A, &B);
  PickOptions o;
  o.gain_lower = 0;
  o.gain_upper = 1000;
  const PickResult r = PickGains(A, B, ManipulatorMask(), PaperManipulatorK(), o);
  EXPECT_TRUE(r.improved) << r.message;
  ExpectWithinBounds(r, ManipulatorMask(), o);
  // Block s² + b k₂ s + b k₁ decays at most at sqrt(b k₁) (double root); the slowest block
  // (b = 1/(m2 + 4 m3)) with k₁ = 1000 limits the whole loop. The optimum sits on a kink of α.
  const double optimum = std::sqrt(B(3, 1) * 1000);
  EXPECT_NEAR(r.objective_after, optimum, 1e-2 * optimum);
  EXPECT_LE(r.objective_after, optimum * (1 + 1e-9));
  EXPECT_NEAR(r.objective_before, 1.0005, 1e-3);
}

TEST(PickTest, ManipulatorMinGainNormUnderDecayBound) {
  Eigen::MatrixXd A, B;
  Manipulator(&A, &B);
  PickOptions o;
  o.objective = PickObjective::kMinGainNorm;
  o.decay_bound = 0.9;
  o.gain_lower = 0;
  o.gain_upper = 1000;
  const PickResult r = PickGains(A, B, ManipulatorMask(), PaperManipulatorK(), o);
  EXPECT_FALSE(r.larger_is_better);
  EXPECT_TRUE(r.feasible_before);
  EXPECT_TRUE(r.improved) << r.message;
  EXPECT_LT(r.objective_after, r.objective_before);
  ExpectWithinBounds(r, ManipulatorMask(), o);
  EXPECT_LE(Abscissa(A, B, r.K), -o.decay_bound);
  EXPECT_NEAR(r.objective_after, r.K.norm(), 1e-12 * r.objective_after);
  // Per block the smallest gains with both roots left of −d are the double root at −d:
  // k₂ = 2d/b, k₁ = d²/b.
  double optimum2 = 0;
  for (double b : {B(1, 0), B(3, 1), B(5, 2)}) optimum2 += std::pow(2 * 0.9 / b, 2) + std::pow(0.81 / b, 2);
  EXPECT_NEAR(r.objective_after, std::sqrt(optimum2), 1e-2 * std::sqrt(optimum2));
}

TEST(PickTest, ManipulatorMaxDampingFloorFromAnOscillatoryStart) {
  Eigen::MatrixXd A, B;
  Manipulator(&A, &B);
  Eigen::MatrixXd K0 = PaperManipulatorK();
  K0(0, 1) = 1;  // low rate feedback: lightly damped complex poles
  K0(1, 3) = 2;
  K0(2, 5) = 3;
  PickOptions o;
  o.objective = PickObjective::kMaxDampingFloor;
  o.decay_bound = 0.1;
  o.gain_lower = 0;
  o.gain_upper = 1000;
  o.input_limits = Eigen::Vector3d(5000, 5000, 5000);
  o.state_radius = 5;
  const PickResult r = PickGains(A, B, ManipulatorMask(), K0, o);
  EXPECT_LT(r.objective_before, 0.2);
  EXPECT_TRUE(r.improved) << r.message;
  EXPECT_GT(r.objective_after, 0.99);  // real poles are reachable: ζ_min = 1
  EXPECT_LE(r.abscissa_after, -o.decay_bound);
  ExpectWithinBounds(r, ManipulatorMask(), o);
}

TEST(PickTest, DampingFloorConstraintIsRespectedByMaxDecay) {
  Eigen::MatrixXd A, B;
  Manipulator(&A, &B);
  PickOptions o;
  o.gain_lower = 0;
  o.gain_upper = 1000;
  o.damping_floor = 0.9;
  const PickResult r = PickGains(A, B, ManipulatorMask(), PaperManipulatorK(), o);
  EXPECT_TRUE(r.improved) << r.message;
  ExpectWithinBounds(r, ManipulatorMask(), o);
  EXPECT_GE(r.damping_after, 0.9);
}

TEST(PickTest, InfeasibleStartIsReportedAndAFeasibleDesignFound) {
  Eigen::MatrixXd A, B;
  Manipulator(&A, &B);
  PickOptions o;
  o.objective = PickObjective::kMinGainNorm;
  o.decay_bound = 0.5;
  o.gain_lower = -100;
  o.gain_upper = 100;
  const PickResult r = PickGains(A, B, ManipulatorMask(), Eigen::MatrixXd::Zero(3, 6), o);
  EXPECT_FALSE(r.feasible_before);  // K = 0 leaves all poles at the origin
  EXPECT_NE(r.message.find("violated"), std::string::npos) << r.message;
  ExpectWithinBounds(r, ManipulatorMask(), o);
  EXPECT_LE(Abscissa(A, B, r.K), -0.5);
}

TEST(PickTest, BadInputThrowsAndOptionsNameTheField) {
  Eigen::MatrixXd A, B;
  FuelCell(&A, &B);
  PickOptions o;
  Eigen::MatrixXd outside = Eigen::MatrixXd::Identity(3, 3);
  outside(0, 1) = 1;
  EXPECT_THROW(PickGains(A, B, FuelCellMask(), outside, o), InputError);
  EXPECT_THROW(PickGains(A, B, FuelCellMask(), Eigen::MatrixXd::Identity(2, 3), o), InputError);
  o.input_limits = Eigen::Vector2d(1, 1);
  EXPECT_THROW(PickGains(A, B, FuelCellMask(), Eigen::MatrixXd::Identity(3, 3), o), InputError);
  o = {};
  o.objective = PickObjective::kMinGainNorm;  // needs decay_bound > 0
  std::string error;
  EXPECT_FALSE(o.IsValid(&error));
  EXPECT_NE(error.find("decay_bound"), std::string::npos);
  EXPECT_THROW(PickGains(A, B, FuelCellMask(), Eigen::MatrixXd::Identity(3, 3), o), InputError);
  o = {};
  o.gain_lower = 5;
  o.gain_upper = 1;
  EXPECT_FALSE(o.IsValid(&error));
  EXPECT_NE(error.find("gain_lower"), std::string::npos);
  EXPECT_TRUE(PickOptions{}.IsValid(&error));
}

}  // namespace
}  // namespace stabilis::design
