// The oriented kernel direction τ of the m×(m+1) homotopy matrix A, its conditioning, the
// pseudo-inverse term A⁺(v − B), and the homotopy control law (Borisevich & Schullerus
// eqs. (13)-(14)).
//
// τ (eq. (14)): A τ = 0, ‖τ‖₂ = 1, det[A; τᵀ] > 0. For a full-row-rank A it is a *pure function
// of A* through the signed maximal minors
//   t_k = (−1)^(k+m) det(A with column k removed),  k = 0..m (0-based),   τ = t / ‖t‖,
// because, expanding det[A; tᵀ] along its last row (row m+1, 1-based column k+1, cofactor sign
// (−1)^(m+1+k+1) = (−1)^(k+m)), det[A; tᵀ] = Σ t_k² = ‖t‖² > 0, and each row a_iᵀ of A gives
// a_iᵀ t = det[A; a_iᵀ] = 0 (a repeated row). So τ is oriented by construction and depends
// smoothly on A wherever rank A = m: it follows the continuation curve through limit points
// (where the λ-component of τ changes sign) without the sign ambiguity of an SVD null vector.
// Example m = 1, A = [1, y₀] (t = 0): t = (−y₀, 1), the paper's τ of eqs. (16)-(17).
// At a simple bifurcation point (dim ker A = 2, Remark 4) t = 0: the status says so; no
// pure function of A can pick the branch there.
//
// Minors are computed after scaling A by 1/max|a_ij| (τ is invariant under positive scaling),
// each by partial-pivoting LU: (m+1) · (2/3)m³ flops. The conditioning monitor is σ_min(A), the
// smallest of the m singular values of the whole A (Jacobi SVD): τ is well defined iff it is
// > 0, and its sensitivity to errors in A is ~ 1/σ_min.
//
// The pseudo-inverse term A⁺(v − B) is the minimum-norm solution p of A p = v − B, computed by
// Eigen's CompleteOrthogonalDecomposition (rank-revealing QR with column pivoting followed by
// an RZ step), not by the normal equations Aᵀ(AAᵀ)⁻¹, which square the condition number.
// Then the law (13) [u; λ^(r_max)] = α τ + A⁺(v − B) gives H^(r) = A(ατ + A⁺(v − B)) + B = v
// (eq. (18)) since Aτ = 0 and AA⁺ = I for full row rank; α moves along the curve.
#pragma once

#include <string>

#include "stabilis/linalg/dense.hpp"

namespace stabilis::homotopy {

enum class KernelStatus {
  kOk,             // rank A = m (σ_min > rank_tolerance · σ_max): τ is well defined
  kRankDeficient,  // σ_min ≤ rank_tolerance · σ_max, or A = 0: τ is NaN
  kNonFinite,      // A has a NaN or Inf entry: τ is NaN
};
const char* KernelStatusToString(KernelStatus status);

struct KernelOptions {
  // σ_min(A)/σ_max(A) at or below this: rank deficient (condition (12) fails numerically).
  double rank_tolerance = 1e-12;
  bool IsValid(std::string* error) const;  // 0 ≤ rank_tolerance < 1
};

struct KernelDirection {
  KernelStatus status = KernelStatus::kOk;
  Eigen::VectorXd tau;   // m+1, unit, A τ = 0, det[A; τᵀ] > 0 (NaN unless kOk)
  Eigen::VectorXd t;     // m+1, signed maximal minors of A / max|a_ij| (unnormalised τ)
  double sigma_min = 0;  // smallest singular value of A (m of them)
  double sigma_max = 0;  // largest singular value of A
};

// t_k = (−1)^(k+m) det(A without column k), k = 0..m. @pre A is m×(m+1), m ≥ 1.
Eigen::VectorXd SignedMaximalMinors(const Eigen::MatrixXd& A);

// τ and the conditioning monitor. @pre A is m×(m+1), m ≥ 1.
KernelDirection ComputeKernelDirection(const Eigen::MatrixXd& A, const KernelOptions& options = {});

// A⁺ rhs, the minimum-norm least-squares solution, by complete orthogonal decomposition.
// @pre rhs.size() == A.rows().
Eigen::VectorXd PseudoInverseTerm(const Eigen::MatrixXd& A, const Eigen::VectorXd& rhs);

struct HomotopyControlResult {
  KernelStatus status = KernelStatus::kOk;  // the kernel's status; control is NaN unless kOk
  Eigen::VectorXd control;                  // m+1: [u; λ^(r_max)] of eq. (13)
  KernelDirection kernel;
  Eigen::VectorXd particular;  // A⁺(v − B), m+1
};

// Eq. (13): [u; λ^(r_max)] = α τ + A⁺(v − B). @pre A m×(m+1), B and v of size m, α > 0.
HomotopyControlResult HomotopyControl(const Eigen::MatrixXd& A, const Eigen::VectorXd& B,
                                      const Eigen::VectorXd& v, double alpha,
                                      const KernelOptions& options = {});

}  // namespace stabilis::homotopy
