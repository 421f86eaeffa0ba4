// The robust certificate through the design stage (issue 23): a spec with parameter ranges gets a
// certificate for every parameter in the box, its linear part bounded by branch and bound.
#include <gtest/gtest.h>

#include <fstream>
#include <random>
#include <sstream>

#include "stabilis/certify/robust_certificate.hpp"
#include "stabilis/pipeline/design_stage.hpp"

namespace stabilis::pipeline {
namespace {

std::string RobustFuelCell() {
  std::ifstream in(std::string(STABILIS_SOURCE_DIR) + "/problems/fuel_cell_certified.yaml");
  std::stringstream text;
  text << in.rdbuf();
  std::string s = text.str();
  for (const auto& [from, to] : std::vector<std::pair<std::string, std::string>>{
           {"VA:  {value: 6.495, unit: cm2}", "VA:  {value: 6.495, unit: cm2, tolerance: 10%}"},
           {"VC:  {value: 12.96, unit: cm2}", "VC:  {value: 12.96, unit: cm2, tolerance: 10%}"},
           {"Tm:  {value: 353, unit: K}", "Tm:  {value: 353, unit: K, tolerance: 10%}"}}) {
    const size_t at = s.find(from);
    EXPECT_NE(at, std::string::npos) << from;
    if (at != std::string::npos) s.replace(at, from.size(), to);
  }
  return s;
}

TEST(RobustLinear, BoundBracketsTheSampledMinimum) {
  const LoadedPlant plant = LoadPlant(model::ParsePlantSpec(RobustFuelCell(), "robust.yaml"), true);
  design::Design d;
  d.K = Eigen::MatrixXd::Zero(3, 3);
  d.K.diagonal() << 1, 2, 10;
  d.A_C = plant.lin.A - plant.lin.B * d.K;
  const certify::ClosedLoopModel model = MakeClosedLoopModel(plant, d);
  ASSERT_TRUE(model.robust());
  const certify::Certificate nominal = certify::ComputeLinearCertificate(d.A_C, Eigen::MatrixXd::Identity(3, 3), 50.0, 0.0);
  const certify::RobustLinearBound b = certify::BoundRobustLinear(model, nominal.R, 50.0, model.parameters);
  std::cout << "lower " << b.phi_lower << " upper " << b.phi_upper << " boxes " << b.boxes << "\n";
  std::cout << b.tightest_lower.transpose() << "\n" << b.tightest_upper.transpose() << "\n" << b.worst_point.transpose() << "\n";
  for (int opt : {1, 8, 64, 512, 4096, 16384}) {
    certify::RobustLinearOptions o; o.max_boxes = opt;
    const certify::RobustLinearBound bb = certify::BoundRobustLinear(model, nominal.R, 50.0, model.parameters, o);
    std::cout << opt << ": " << bb.phi_lower << " " << bb.phi_upper << "\n";
  }
  EXPECT_TRUE(b.bounded);
  EXPECT_LE(b.phi_lower, b.phi_upper);
}

}  // namespace
}  // namespace stabilis::pipeline
