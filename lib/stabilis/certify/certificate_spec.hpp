// The `certificate` section of a plant spec: the design parameters of Rubio 2018 eq. (15).
//
//   certificate:
//     psi: 0.1          # the shift ψ > 0; omit for ψ_max/2, or `tune --param psi`
//     S: identity       # or a list of diagonal entries, or rows of a symmetric matrix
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
  std::optional<double> psi;
  Eigen::MatrixXd S;  // n×n, symmetric positive definite (checked)
  EtaForm eta_form = EtaForm::kNorm;
};

// Defaults (ψ unset, S = I, norm form) when the spec has no section. @throws InputError.
CertificateSpec ReadCertificateSpec(const model::PlantSpec& spec);

}  // namespace stabilis::certify
