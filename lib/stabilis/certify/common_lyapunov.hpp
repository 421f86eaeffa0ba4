// A common Lyapunov function over a parameter box (issue 23): when the R solved from the nominal
// A_C does not prove −(A_C(p)ᵀR + RA_C(p) + ψR) ≻ 0 for every p in the box, search for one that
// does with a semidefinite program, then prove it with the branch and bound of
// robust_certificate.hpp. The SDP proposes; the proof (and after it the independent verifier,
// which is handed only the stored R) decides.
//
// The program, over the samples p_1..p_N of the box (the nominal point, its vertices or, with many
// parameters, each one's two ends and a seeded draw of vertices, and the points where an earlier
// proof found λ_min smallest): for a shift s,
//   LMI(s):  −(A_vᵀR + RA_v + sR) ⪰ 0  (A_v = A_C(p_v), every v),   I ⪯ R ⪯ γI.
// Feasibility in s is monotone (a larger s asks more of every A_v), so the largest feasible shift
// s_max is found by bisection on
//   maximise t  s.t.  −(A_vᵀR + RA_v + sR) ⪰ t·I/‖A_v‖-scaled,  I ⪯ R ⪯ κ_max·I,
// (feasible ⟺ t* > 0); no s ≥ −2 max_v α(A_v) can be feasible (α the spectral abscissa), which
// caps the bisection and, when ψ alone reaches it, proves that no R exists for that ψ. At the
// certificate's shift s = ψ + β (β = `decay_fraction`·(s_max − ψ), the decay asked at the samples
// beyond ψ; with ψ free, ψ = β = 0.45·s_max, which maximises the product ψβ that the region's test
// and the ultimate level depend on, a tenth away from infeasibility) R is the best-conditioned
// solution: minimise γ s.t. LMI(s), I ⪯ R ⪯ γI. With S′(p) ⪰ βR at the samples, λ_min(S′(p), R) ≥ β
// there; BoundRobustLinear then bounds it over the whole box.
// When that proof fails, the point where it found λ_min smallest and the centre of its tightest
// sub-box join the samples and the program runs again (`cutting_rounds` times at most).
//
// The certificate then solves the shifted Lyapunov equation with S = S′(p₀) = −(A_C(p₀)ᵀR +
// RA_C(p₀)
// + ψR), whose solution is R again: the claim keeps its shape, only S is no longer the spec's.
//
// Solver: DSDP 5.8 (Debian libdsdp-dev), a dual-scaling interior-point method. The LMIs above are
// its dual form C − Σ yᵢAᵢ ⪰ 0 with y = (the entries of R, t or γ) directly, the data are small
// dense blocks, and it needs nothing beyond BLAS/LAPACK (SDPA, the other Debian SDP solver, brings
// MUMPS and wants the primal form). Its accuracy does not matter here: the answer is proven.
#pragma once

#include <string>
#include <vector>

#include "stabilis/certify/region.hpp"
#include "stabilis/certify/robust_certificate.hpp"
#include "stabilis/certify/robust_record.hpp"
#include "stabilis/linalg/dense.hpp"

namespace stabilis::certify {

// One semidefinite program's answer.
struct LyapunovLmiSolution {
  bool solved = false;     // DSDP converged (or stopped with a usable point)
  Eigen::MatrixXd R;       // symmetric; I ⪯ R up to the solver's accuracy
  double objective = 0.0;  // t* (MaximiseLyapunovSlack) or γ* (MinimiseLyapunovCondition)
  int iterations = 0;
  std::string status;  // DSDP's stop reason and solution type, for people
};

// maximise t s.t. −(A_vᵀR + RA_v + shift·R)/‖A_v + shift/2·I‖_F ⪰ t·I for every v, I ⪯ R ⪯ cap·I.
// t* > 0 ⟺ LMI(shift) is strictly feasible with κ(R) ≤ cap. @pre A non-empty, all n×n, cap > 1.
LyapunovLmiSolution MaximiseLyapunovSlack(const std::vector<Eigen::MatrixXd>& A, double shift,
                                          double cap);

// minimise γ s.t. −(A_vᵀR + RA_v + shift·R) ⪰ 0 for every v, I ⪯ R ⪯ γI. @pre as above.
LyapunovLmiSolution MinimiseLyapunovCondition(const std::vector<Eigen::MatrixXd>& A, double shift);

struct CommonLyapunovOptions {
  int max_vertices = 32;         // all vertices up to this many; else each parameter's two ends
                                 // (others nominal) and a seeded draw of this many vertices
  double max_condition = 1e4;   // κ(R) ≤ this in the feasibility programs
  int bisection_steps = 8;       // on the shift (to 2^-8 of -2 max_v alpha(A_v))
  double decay_fraction = 0.5;  // β = this · (s_max − ψ)
  int cutting_rounds = 6;        // programs re-run with the proof's worst points added
  bool psi_free = false;         // ψ was not given: ψ = β = 0.45·s_max (the file comment)
  RobustLinearOptions linear;   // the proof of each candidate

  bool IsValid(std::string* error) const;
};

struct CommonLyapunovResult {
  bool found = false;           // R proven over the box: linear.bounded and linear.phi_lower > 0
  Eigen::MatrixXd R;            // the candidate (the last one, when not found)
  double psi = 0.0;              // the shift the candidate is for (the given ψ, or the one chosen)
  RobustLinearBound linear;     // the proof of the last candidate
  CommonLyapunovRecord record;  // the numbers for design.json and people
  std::string message;          // why not found ("" when found)
};

// The search in the file comment on `model.parameters`, for shift ψ. @pre model.robust(), ψ > 0.
// @throws PreconditionError for invalid options.
CommonLyapunovResult SearchCommonLyapunov(const ClosedLoopModel& model, double psi,
                                          const CommonLyapunovOptions& options = {});

}  // namespace stabilis::certify
