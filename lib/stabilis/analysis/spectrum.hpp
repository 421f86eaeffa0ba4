// Eigenvalues of a real state matrix, with the per-mode numbers a control engineer reads.
//
// For ẋ = A x each eigenvalue λ = σ + iω of A is a mode e^{λt}. Stabilis reports, per mode,
//
//   natural frequency   ω_n = |λ|                                  [rad / time unit]
//   damping ratio       ζ   = −Re λ / |λ|          (ζ = 0 for λ = 0, see below)
//   time constant       τ   = 1 / |Re λ|           (+∞ when Re λ = 0)
//
// and the spectral abscissa α(A) = max_i Re λ_i. A is asymptotically stable iff α(A) < 0; the
// shifted Lyapunov equation of Rubio 2018 eq. (9), A_Cᵀ R + R A_C + ψ R = −S, has a solution
// R ≻ 0 for S ≻ 0 iff α(A_C) < −ψ/2 (DESIGN.md), so the largest admissible ψ is −2 α(A_C).
//
// ζ for λ = 0 is a convention: an integrator is marginal, like an undamped oscillator, so it
// gets ζ = 0 (MATLAB's damp() gives −1 there, an artefact of −cos∠0). With this convention
// ζ ≤ 0 ⟺ Re λ ≥ 0 ⟺ the mode does not decay.
//
// Method: LAPACK DGEEV (Hessenberg QR on the balanced matrix, permutation + diagonal scaling,
// ≈ 10 n³ flops for eigenvalues only). Balancing matters for plants such as the fuel cell whose
// entries span many decades; Eigen's EigenSolver does not balance, which is why LAPACK is used.
// The eigenvalues are backward stable: exact for some A + E with ‖E‖ ≲ p(n)·eps·‖D⁻¹AD‖.
#pragma once

#include <Eigen/Core>
#include <complex>
#include <string>
#include <vector>

namespace stabilis::analysis {

// One eigenvalue of A with the numbers derived from it (see the header comment for formulas).
struct Mode {
  std::complex<double> eigenvalue;
  double damping_ratio = 0;      // ζ = −Re λ / |λ|; 0 for λ = 0; in [−1, 1]
  double time_constant = 0;      // 1 / |Re λ|; +∞ if Re λ = 0
  double natural_frequency = 0;  // |λ|
};

// Numerical status of a spectrum computation (Eigen's ComputationInfo shape).
enum class SpectrumInfo {
  kSuccess,          // every eigenvalue converged
  kNoConvergence,    // the QR iteration failed (DGEEV info > 0); modes holds what converged
};
std::string SpectrumInfoToString(SpectrumInfo info);
bool StringToSpectrumInfo(const std::string& text, SpectrumInfo* out);  // the inverse

// An eigenvalue for messages and reports: "-2" for a real one, "-1 + 3i" / "-1 - 3i" otherwise
// (six significant digits).
std::string EigenvalueToString(std::complex<double> z);

struct Spectrum {
  // Sorted by real part ascending (most damped first; modes.back() is a dominant mode). Real
  // parts within SpectrumTieTolerance(A) of each other count as tied (so the order does not
  // depend on roundoff); ties are broken by |Im λ| ascending, and a conjugate pair is adjacent
  // with the positive imaginary part first. Complex pairs of a real A are exact conjugates.
  std::vector<Mode> modes;
  double spectral_abscissa = 0;  // α(A) = max_i Re λ_i over the converged eigenvalues
  SpectrumInfo info = SpectrumInfo::kSuccess;

  // The eigenvalues in the order of `modes`.
  Eigen::VectorXcd Eigenvalues() const;
  // True iff info is kSuccess and every Re λ < 0.
  bool IsHurwitz() const { return info == SpectrumInfo::kSuccess && spectral_abscissa < 0; }
};

// The spectrum of the square real matrix A (n ≥ 1).
//
// @throws stabilis::InputError "ComputeSpectrum: ..." if A is empty, not square or has a
//         non-finite entry.
// A convergence failure is not thrown: it is reported in Spectrum::info.
Spectrum ComputeSpectrum(const Eigen::MatrixXd& A);

// Real parts closer than 8·n·eps·‖A‖_F are tied in the order of Spectrum::modes: that is the
// size of the eigenvalue error of a well-conditioned eigenvalue of A.
double SpectrumTieTolerance(const Eigen::MatrixXd& A);

// Mode numbers of one eigenvalue (the formulas above). Exposed for callers that already have λ.
Mode MakeMode(std::complex<double> eigenvalue);

}  // namespace stabilis::analysis
