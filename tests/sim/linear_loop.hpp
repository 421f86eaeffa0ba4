// The stiff linear plant of the closed-loop tests (eigenvalues of A_C about −1 and −1000,
// non-normal) and an unlimited continuous or sampled state feedback for it. Shared by
// closed_loop_test.cpp (CVODE) and closed_loop_one_step_test.cpp (Rodas4, ExpRK4).
#pragma once

#include <Eigen/Dense>

#include <limits>

#include "stabilis/model/plant_model.hpp"
#include "stabilis/model/spec.hpp"
#include "stabilis/sim/controller.hpp"

namespace stabilis::sim::test_plants {

inline constexpr const char* kLinear = R"(stabilis: 1
name: linear
states: [{name: x1}, {name: x2}]
inputs: [{name: u1}]
dynamics:
  x1: -x1 + 50*x2
  x2: 3*x1 - 2*x2 + u1
operating_point:
  states: [0, 0]
  inputs: [0]
)";

struct Linear {
  model::PlantSpec spec = model::ParsePlantSpec(kLinear, "linear.yaml");
  model::PlantModel model{spec};
  Eigen::Matrix2d A{{-1, 50}, {3, -2}};
  Eigen::Vector2d B{0, 1};
  Eigen::RowVector2d K{{5, 1000}};
};

// u = u* − K(x − x*) without limits; sampled with period ts when ts > 0.
inline StateFeedbackData Feedback(const Eigen::MatrixXd& K, const Eigen::VectorXd& x_star,
                                  const Eigen::VectorXd& u_star, double ts = 0) {
  constexpr double kInf = std::numeric_limits<double>::infinity();
  StateFeedbackData d;
  d.K = K;
  d.x_star = x_star;
  d.u_star = u_star;
  d.u_min = Eigen::VectorXd::Constant(K.rows(), -kInf);
  d.u_max = Eigen::VectorXd::Constant(K.rows(), kInf);
  d.rate_limit = Eigen::VectorXd::Constant(K.rows(), kInf);
  d.sample_period = ts;
  return d;
}
inline StateFeedbackData Feedback(const Eigen::MatrixXd& K, double ts = 0) {
  return Feedback(K, Eigen::VectorXd::Zero(K.cols()), Eigen::VectorXd::Zero(K.rows()), ts);
}

}  // namespace stabilis::sim::test_plants
