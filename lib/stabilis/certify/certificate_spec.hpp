// The `certificate` section of a plant spec: the design parameters of Rubio 2018 eq. (15).
//
//   certificate:
//     psi: 0.1          # the shift ψ > 0; omit for ψ_max/2, or `tune --param psi`
//     S: identity       # or a list of diagonal entries, or rows of a symmetric matrix, or
//                       # `scaled`: S = diag(1/s_i²) with each state's scale s_i (StateScales),
//                       # the identity in the coordinates e_i/s_i, so that no state's unit
//                       # dominates the certificate's shape
//     eta_form: norm    # η = λ_max(R) δ̄²/ψ, the only form a design's region uses: the paper's
//                       # δ̄ᵀRδ̄/ψ (`quadratic`) needs componentwise bounds of the remainder, which
//                       # the region proof does not produce, and is refused with its position
#pragma once

#include <optional>

#include "stabilis/certify/certificate.hpp"
#include "stabilis/linalg/dense.hpp"
#include "stabilis/model/spec.hpp"

namespace stabilis::certify {

struct CertificateSpec {
  enum class SRule { kIdentity, kGiven, kScaled, kOptimize };  // kOptimize: shape_search.hpp
  std::optional<double> psi;
  Eigen::MatrixXd S;  // n×n, symmetric positive definite (checked); kScaled: I until resolved; kOptimize: I
  SRule S_rule = SRule::kIdentity;
  SourcePosition S_where;  // of `S:` (the section's, or the spec's first line, without one)
  EtaForm eta_form = EtaForm::kNorm;
};

// Defaults (ψ unset, S = I, norm form) when the spec has no section. @throws InputError.
// `S: scaled` needs the operating point: see ResolveCertificateSpec.
CertificateSpec ReadCertificateSpec(const model::PlantSpec& spec);

// The scale of a state, for `S: scaled` and for the mixed-scale note: half the width of its
// bounds when both are finite, else |x*_i| when that is not 0, else none (value 0).
struct StateScale {
  double value = 0.0;
  enum class From { kNone, kBounds, kOperatingPoint } from = From::kNone;
};
std::vector<StateScale> StateScales(const model::PlantSpec& spec, const Eigen::VectorXd& x_star);

// `S: scaled` made concrete at the operating point x*: S = diag(1/s_i²). @throws InputError at
// `S:` when a state has no scale (no finite bounds and x*_i = 0), naming the state.
void ResolveCertificateSpec(const model::PlantSpec& spec, const Eigen::VectorXd& x_star, CertificateSpec* c);

// How S was chosen, in the spec's names, for people ("identity", "given in the spec",
// "scaled: S = diag(1/s²) with s = T 350 K (operating point), ..."). x_star as for StateScales.
std::string DescribeS(const model::PlantSpec& spec, const Eigen::VectorXd& x_star, const CertificateSpec& c);

// With S = I and state scales that differ by 100× or more (StateScales, over the states that
// have one): the note that the certificate's shape is dominated by the largest-scaled state, with
// both states and their scales, and the way out (`certificate.S: scaled`); "" otherwise.
std::string MixedScaleNote(const model::PlantSpec& spec, const Eigen::VectorXd& x_star, const CertificateSpec& c);

}  // namespace stabilis::certify
