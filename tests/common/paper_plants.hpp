// The paper plants' linearizations, written out by hand for tests that must not depend on
// the spec reader (Rubio 2018 eqs. (46) and (55)).
#pragma once

#include "stabilis/design/gain_mask.hpp"
#include "stabilis/linalg/dense.hpp"

namespace stabilis::testing_data {

// Rubio 2018 §5.1, Table 1: PEM fuel cell linearisation, A = 0 and B upper triangular.
inline void FuelCell(Eigen::MatrixXd* A, Eigen::MatrixXd* B) {
  const double Rm = 8.3144, Tm = 353, VA = 6.495, VC = 12.96, Nm = 35, Fm = 96485, Ac = 136.7;
  const double Kr = Nm / (4 * Fm);
  *A = Eigen::MatrixXd::Zero(3, 3);
  *B = Eigen::MatrixXd::Zero(3, 3);
  (*B)(0, 0) = Rm * Tm / VA;
  (*B)(0, 2) = -Rm * Tm / VA * 2 * Kr * Ac;
  (*B)(1, 1) = Rm * Tm / VC;
  (*B)(1, 2) = -Rm * Tm / VC * Kr * Ac;
  (*B)(2, 2) = Rm * Tm / VC * 2 * Kr * Ac;
}

// Rubio 2018 §5.2, Table 3: cylindrical manipulator, three double integrators.
inline void Manipulator(Eigen::MatrixXd* A, Eigen::MatrixXd* B) {
  const double J13 = 0.04624 + 0.02545 + 0.03616, m2 = 0.34, m3 = 0.34;
  *A = Eigen::MatrixXd::Zero(6, 6);
  (*A)(0, 1) = (*A)(2, 3) = (*A)(4, 5) = 1;
  *B = Eigen::MatrixXd::Zero(6, 3);
  (*B)(1, 0) = 1 / J13;
  (*B)(3, 1) = 1 / (m2 + 4 * m3);
  (*B)(5, 2) = 1 / m3;
}

// The paper's main-state gains (Sec. 5.1.3: K = diag(1, 2, 10); Sec. 5.2.3: 200/500/600)
// and their masks (u_i <- x_i; u1 <- x1,x2, u2 <- x3,x4, u3 <- x5,x6).
inline Eigen::MatrixXd PaperFuelCellK() { return Eigen::Vector3d(1, 2, 10).asDiagonal(); }
inline Eigen::MatrixXd PaperManipulatorK() {
  Eigen::MatrixXd K = Eigen::MatrixXd::Zero(3, 6);
  K(0, 0) = K(0, 1) = 200;
  K(1, 2) = K(1, 3) = 500;
  K(2, 4) = K(2, 5) = 600;
  return K;
}
inline design::GainMask FuelCellMask() { return design::MaskFromLists(3, 3, {{0}, {1}, {2}}); }
inline design::GainMask ManipulatorMask() { return design::MaskFromLists(3, 6, {{0, 1}, {2, 3}, {4, 5}}); }

}  // namespace stabilis::testing_data
