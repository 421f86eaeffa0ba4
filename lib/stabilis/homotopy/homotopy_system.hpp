// The parameter-homotopy system of Borisevich & Schullerus, Sec. 4: the plant (1) blended
// with a linear companion by H = (1 − λ) η + λ y (eq. (8)), and its r_j-th derivatives
// arranged as H^(r) = A(x, z, Λ) [u; λ^(r_max)] + B(x, z, Λ) (eqs. (9)-(11)).
//
// Extra controller states (the convention every user of this class relies on):
//   z ∈ ℝ^{Σ r_j}  the companion (eq. (7)): for each output j a chain of r_j integrators
//                  η_j^(r_j) = u_j driven by the plant's own input u_j, stored output by output
//                  z = (η₁, η̇₁, …, η₁^(r₁−1), η₂, …, η_m^(r_m−1)); z_index(j, k) = η_j^(k).
//   Λ ∈ ℝ^{r_max}  the homotopy parameter and its derivatives Λ = (λ, λ̇, …, λ^(r_max−1))
//                  (Λ̄ of eq. (11)); the new input w = λ^(r_max) drives the chain Λ̇ = (Λ₂, …, w).
//   Initial values z(0) = 0, Λ(0) = 0 (Theorem 1); the controller's state is (z, Λ), of size
//   Σ r_j + r_max, and its input [u; w] is the output of the law (13) (kernel_direction.hpp).
//
// Eq. (9), written with Leibniz's rule and (1 − λ)^(l) = −λ^(l) for l ≥ 1, for row j, r = r_j:
//   H_j^(k) = (1 − λ) η_j^(k) + λ L_f^k h_j + Σ_{l=1}^{k} C(k,l) λ^(l) (L_f^{k−l} h_j − η_j^(k−l)),
//                                                                      k < r (state functions)
//   H_j^(r) = [(1 − λ) e_jᵀ + λ A_j(x)] u + λ B_j(x)
//             + Σ_{l=1}^{r−1} C(r,l) λ^(l) (L_f^{r−l} h_j − η_j^(r−l)) + λ^(r) (h_j − η_j),
// with A_j, B_j the plant's decoupling row and drift (eqs. (3)-(4)). Hence (eq. (11)):
//   A(j, i) = λ A_ji(x) + (1 − λ) δ_ji (i < m),   A(j, m) = h_j − η_j if r_j = r_max, else 0;
//   B_j     = λ B_j(x) + Σ_{l=1}^{r_j−1} C(r_j,l) Λ_l (L_f^{r_j−l} h_j − η_j^(r_j−l))
//             + [r_j < r_max] Λ_{r_j} (h_j − η_j).
// For r_j < r_max the term λ^(r_j) is a state (in Λ), not the input λ^(r_max); the paper's
// eq. (11) writes A₂ λ^(r_max) for every row, which is exact only when all r_j are equal.
#pragma once

#include <ginac/ginac.h>

#include <vector>

#include "stabilis/homotopy/affine_model.hpp"
#include "stabilis/homotopy/feedback_linearization.hpp"
#include "stabilis/linalg/dense.hpp"
#include "stabilis/model/plant_model.hpp"
#include "stabilis/model/tape.hpp"

namespace stabilis::homotopy {

// C(n, k) for 0 ≤ k ≤ n (exact in double for the small n used here).
double Binomial(int n, int k);

class HomotopySystem {
 public:
  // @throws PreconditionError if some output has no relative degree (fl.status is
  //         kNoRelativeDegree). A singular plant decoupling matrix is allowed: that is the
  //         case the homotopy is for.
  HomotopySystem(const AffineModel& model, const FeedbackLinearization& fl);

  int n() const { return n_; }
  int m() const { return m_; }
  int nz() const { return static_cast<int>(z_.size()); }  // Σ r_j
  int r_max() const { return r_max_; }
  const std::vector<int>& r() const { return r_; }
  int z_index(int j, int k) const { return offset_[static_cast<size_t>(j)] + k; }  // η_j^(k)

  // Symbols: plant states x (the model's), z, Λ (created here, named eta1, eta1_d1, ...,
  // lambda, lambda_d1, ...), the input w = λ^(r_max) ("lambda_d<r_max>").
  const std::vector<GiNaC::symbol>& x() const { return x_; }
  const std::vector<GiNaC::symbol>& u() const { return u_; }
  const std::vector<GiNaC::symbol>& z() const { return z_; }
  const std::vector<GiNaC::symbol>& Lambda() const { return Lambda_; }
  const GiNaC::symbol& w() const { return w_; }

  // Eq. (11): A is m×(m+1), columns 0..m−1 multiply u, column m multiplies λ^(r_max).
  const model::ExprMatrix& A() const { return A_; }
  const std::vector<GiNaC::ex>& B() const { return B_; }
  // H_j^(k), k = 0..r_j−1, stacked like z (entry z_index(j, k)): what an outer loop feeds back.
  const std::vector<GiNaC::ex>& H() const { return H_; }

  // Numeric A, B (and optionally the stacked H) at (x, z, Λ), from one compiled tape.
  // Not thread-safe (shared tape workspace). @pre sizes n, nz(), r_max().
  void Evaluate(const Eigen::VectorXd& x, const Eigen::VectorXd& z, const Eigen::VectorXd& Lambda,
                Eigen::MatrixXd* A, Eigen::VectorXd* B, Eigen::VectorXd* H = nullptr);

  // The compiled tape Evaluate runs: inputs (x, z, Λ) (n + nz() + r_max()), outputs A row-major
  // ((m+1) per row), then B (m), then H (nz()). `stabilis export` prints this very tape as C++
  // (model/tape_codegen.hpp), so the exported model functions are the simulated ones.
  const model::Tape& tape() const { return tape_; }

  // The controller's own dynamics: ż (chains with η_j^(r_j) = u_j) and Λ̇ (chain ending in w),
  // for control = [u; w] of size m + 1.
  void ControllerDerivative(const Eigen::VectorXd& z, const Eigen::VectorXd& Lambda,
                            const Eigen::VectorXd& control, Eigen::VectorXd* z_dot,
                            Eigen::VectorXd* Lambda_dot) const;

 private:
  int n_ = 0, m_ = 0, r_max_ = 0;
  std::vector<int> r_, offset_;
  std::vector<GiNaC::symbol> x_, u_, z_, Lambda_;
  GiNaC::symbol w_;
  model::ExprMatrix A_;
  std::vector<GiNaC::ex> B_, H_;
  model::Tape tape_;  // inputs (x, z, Λ); outputs A row-major, B, H
  std::vector<double> inputs_, values_;
};

}  // namespace stabilis::homotopy
