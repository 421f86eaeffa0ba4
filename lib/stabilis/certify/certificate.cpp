#include "stabilis/certify/certificate.hpp"

#include <algorithm>
#include <cctype>
#include <chrono>
#include <cmath>
#include <limits>
#include <sstream>

#include "stabilis/certify/common_lyapunov.hpp"
#include "stabilis/certify/moving_equilibrium.hpp"
#include "stabilis/certify/robust_certificate.hpp"
#include "stabilis/model/error.hpp"

namespace stabilis::certify {

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

void CheckSquare(const char* function, const char* name, const Eigen::MatrixXd& M, Eigen::Index n) {
  if (M.rows() != n || M.cols() != n) {
    throw PreconditionError(std::string(function) + ": " + name + " is " + std::to_string(M.rows()) + "x" +
                             std::to_string(M.cols()) + ", expected " + std::to_string(n) + "x" +
                             std::to_string(n));
  }
  if (!M.allFinite()) throw PreconditionError(std::string(function) + ": " + name + " has non-finite entries");
}

void CheckPsi(const char* function, double psi) {
  if (!(psi > 0.0) || !std::isfinite(psi)) {
    throw PreconditionError(std::string(function) + ": psi = " + std::to_string(psi) + ", expected a finite value > 0");
  }
}

// Solves (15) and fills the numbers; returns false (certificate status set) when there is no usable R.
bool SolveAndNumber(const Eigen::MatrixXd& A_C, const Eigen::MatrixXd& S, double psi,
                    const LyapunovOptions& options, Certificate* certificate) {
  const LyapunovSolution solution = SolveShiftedLyapunov(A_C, S, psi, options);
  if (solution.status == LyapunovSolution::Status::kNoSolution) {
    *certificate = Certificate{};
    certificate->S = S;
    certificate->psi = psi;
    certificate->psi_max = solution.psi_max;
    certificate->status = Certificate::Status::kNoSolution;
    certificate->message = "no certificate: " + solution.message;
    return false;
  }
  if (solution.status == LyapunovSolution::Status::kFailed) {
    *certificate = Certificate{};
    certificate->S = S;
    certificate->psi = psi;
    certificate->psi_max = solution.psi_max;
    certificate->status = Certificate::Status::kNumericalFailure;
    certificate->message = "Lyapunov solve failed: " + solution.message;
    return false;
  }
  *certificate = ComputeCertificateNumbers(solution.R, S, psi);
  certificate->psi_max = solution.psi_max;
  certificate->lyapunov_residual = solution.scaled_residual;
  if (solution.status == LyapunovSolution::Status::kIllConditioned) {
    certificate->message = "warning: " + solution.message + "; ";
  }
  return certificate->status != Certificate::Status::kNumericalFailure;
}

std::string Number(double v) {
  std::ostringstream text;
  text.precision(6);
  text << v;
  return text.str();
}

}  // namespace

std::string EtaFormToString(EtaForm form) { return form == EtaForm::kNorm ? "norm" : "quadratic"; }

bool StringToEtaForm(const std::string& text, EtaForm* form) {
  if (text == "norm") *form = EtaForm::kNorm;
  else if (text == "quadratic") *form = EtaForm::kQuadratic;
  else return false;
  return true;
}

std::string CertificateBoundToString(Certificate::Bound bound) {
  switch (bound) {
    case Certificate::Bound::kGiven: return "given";
    case Certificate::Bound::kEstimate: return "estimate";
    case Certificate::Bound::kIntervalProof: return "interval_proof";
  }
  return "unknown";
}

std::string CertificateStatusToString(Certificate::Status status) {
  switch (status) {
    case Certificate::Status::kCertified: return "certified";
    case Certificate::Status::kNoRegion: return "no_region";
    case Certificate::Status::kEstimateOnly: return "estimate_only";
    case Certificate::Status::kNotProvable: return "not_provable";
    case Certificate::Status::kNoSolution: return "no_solution";
    case Certificate::Status::kNumericalFailure: return "numerical_failure";
  }
  return "unknown";
}

bool StringToCertificateBound(const std::string& text, Certificate::Bound* out) {
  using B = Certificate::Bound;
  for (B b : {B::kGiven, B::kEstimate, B::kIntervalProof}) {
    if (text == CertificateBoundToString(b)) {
      *out = b;
      return true;
    }
  }
  return false;
}

bool StringToCertificateStatus(const std::string& text, Certificate::Status* out) {
  using S = Certificate::Status;
  for (S s : {S::kCertified, S::kNoRegion, S::kEstimateOnly, S::kNotProvable, S::kNoSolution, S::kNumericalFailure}) {
    if (text == CertificateStatusToString(s)) {
      *out = s;
      return true;
    }
  }
  return false;
}

double Certificate::Envelope(double t, double e0_squared_norm) const {
  return mu * std::exp(-phi * t) * e0_squared_norm + eps;
}

std::string Certificate::BriefReport() const {
  std::ostringstream text;
  text << CertificateStatusToString(status) << ": psi=" << psi << " mu=" << mu << " phi=" << phi;
  // No region: η, ε and c were never set (the message says how far the best scanned level missed).
  if (status != Status::kNoRegion)
    text << " eta=" << eta << " eps_c=" << eps << " region_c=" << region_c;
  if (status != Status::kNoRegion && eps_attracting > 0.0 && eps_attracting != eps)
    text << " eps_T=" << eps_attracting;
  text << " (" << CertificateBoundToString(bound) << ")";
  if (!message.empty()) text << " — " << message;
  return text.str();
}

bool CertificateOptions::IsValid(std::string* error) const {
  std::string inner;
  std::ostringstream text;
  if (!(psi >= 0.0) || !std::isfinite(psi)) text << "psi = " << psi << ", expected finite >= 0 (0 = psi_max/2)";
  else if (!interval_proof && !estimate) text << "interval_proof and estimate are both off";
  else if (!lyapunov.IsValid(&inner)) text << "lyapunov: " << inner;
  else if (!region.IsValid(&inner)) text << "region: " << inner;
  else if (!robust_linear.IsValid(&inner)) text << "robust_linear: " << inner;
  else if (common_cutting_rounds < 0) text << "common_cutting_rounds must be >= 0";
  else if (!estimate_options.IsValid(&inner)) text << "estimate_options: " << inner;
  else if (!(relative_margin > 0.0 && relative_margin < 0.01)) text << "relative_margin = " << relative_margin << ", expected in (0, 0.01)";
  else if (prove_attempts < 1) text << "prove_attempts = " << prove_attempts << ", expected >= 1";
  else return true;
  if (error) *error = "CertificateOptions: " + text.str();
  return false;
}

Certificate ComputeCertificateNumbers(const Eigen::MatrixXd& R, const Eigen::MatrixXd& S, double psi) {
  const Eigen::Index n = R.rows();
  if (n == 0) throw PreconditionError("ComputeCertificateNumbers: R is empty");
  CheckSquare("ComputeCertificateNumbers", "R", R, n);
  CheckSquare("ComputeCertificateNumbers", "S", S, n);
  Certificate c;
  c.R = 0.5 * (R + R.transpose());
  c.S = 0.5 * (S + S.transpose());
  c.psi = psi;
  c.region_c = kInf;
  c.region_radius = kInf;
  const Eigen::VectorXd lambda_R =
      Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(c.R, Eigen::EigenvaluesOnly).eigenvalues();
  c.lambda_min_R = lambda_R(0);
  c.lambda_max_R = lambda_R(n - 1);
  if (!(c.lambda_min_R > 0.0)) {
    c.status = Certificate::Status::kNumericalFailure;
    c.message = "R is not positive definite (lambda_min(R) = " + Number(c.lambda_min_R) + ")";
    return c;
  }
  if (Eigen::LLT<Eigen::MatrixXd>(c.S).info() != Eigen::Success) {
    c.status = Certificate::Status::kNumericalFailure;
    c.message = "S is not positive definite";
    return c;
  }
  // φ = λ_min of the pencil S v = λ R v, by Cholesky of R (Eigen's Ax_lBx), never eig(S R⁻¹).
  Eigen::GeneralizedSelfAdjointEigenSolver<Eigen::MatrixXd> pencil(c.S, c.R, Eigen::EigenvaluesOnly | Eigen::Ax_lBx);
  if (pencil.info() != Eigen::Success) {
    c.status = Certificate::Status::kNumericalFailure;
    c.message = "generalized eigenproblem (S, R) failed";
    return c;
  }
  c.phi = pencil.eigenvalues()(0);
  c.mu = c.lambda_max_R / c.lambda_min_R;
  if (!(c.phi > 0.0)) {
    c.status = Certificate::Status::kNumericalFailure;
    c.message = "phi = lambda_min(S, R) = " + Number(c.phi) + " is not positive";
    return c;
  }
  c.status = Certificate::Status::kCertified;
  c.certified = true;
  return c;
}

void ApplyDisturbanceBound(double delta_bar, Certificate* c) {
  if (!(delta_bar >= 0.0) || !std::isfinite(delta_bar)) {
    throw PreconditionError("ApplyDisturbanceBound: delta_bar = " + std::to_string(delta_bar) +
                             ", expected a finite value >= 0");
  }
  c->eta_form = EtaForm::kNorm;
  c->delta_bar = delta_bar;
  c->eta = c->lambda_max_R * delta_bar * delta_bar / c->psi;
  c->eps = c->eta / (c->lambda_min_R * c->phi);
  c->ultimate_c = c->eta / c->phi;
  c->attracting_c = c->ultimate_c;
  c->eps_attracting = c->eps;
}

void ApplyDisturbanceBound(const Eigen::VectorXd& delta_bound, EtaForm form, Certificate* c) {
  if (delta_bound.size() != c->R.rows() || !delta_bound.allFinite() || (delta_bound.array() < 0.0).any()) {
    throw PreconditionError("ApplyDisturbanceBound: delta_bound must have " + std::to_string(c->R.rows()) +
                             " finite entries >= 0");
  }
  if (form == EtaForm::kNorm) {
    ApplyDisturbanceBound(delta_bound.norm(), c);
    return;
  }
  c->eta_form = EtaForm::kQuadratic;
  c->delta_bar = delta_bound.norm();
  c->eta = delta_bound.dot(c->R.cwiseAbs() * delta_bound) / c->psi;
  c->eps = c->eta / (c->lambda_min_R * c->phi);
  c->ultimate_c = c->eta / c->phi;
  c->attracting_c = c->ultimate_c;
  c->eps_attracting = c->eps;
}

Certificate ComputeLinearCertificate(const Eigen::MatrixXd& A_C, const Eigen::MatrixXd& S, double psi,
                                     double delta_bar, const LyapunovOptions& options) {
  return ComputeLinearCertificate(A_C, S, psi, Eigen::VectorXd::Constant(1, delta_bar), EtaForm::kNorm, options);
}

Certificate ComputeLinearCertificate(const Eigen::MatrixXd& A_C, const Eigen::MatrixXd& S, double psi,
                                     const Eigen::VectorXd& delta_bound, EtaForm form,
                                     const LyapunovOptions& options) {
  const char* fn = "ComputeLinearCertificate";
  if (A_C.rows() == 0) throw PreconditionError(std::string(fn) + ": A_C is empty");
  CheckSquare(fn, "A_C", A_C, A_C.rows());
  CheckSquare(fn, "S", S, A_C.rows());
  CheckPsi(fn, psi);
  const bool scalar = delta_bound.size() == 1 && form == EtaForm::kNorm;
  if (!scalar && delta_bound.size() != A_C.rows()) {
    throw PreconditionError(std::string(fn) + ": delta_bound has " + std::to_string(delta_bound.size()) +
                             " entries, expected " + std::to_string(A_C.rows()));
  }
  if (!delta_bound.allFinite() || (delta_bound.array() < 0.0).any()) {
    throw PreconditionError(std::string(fn) + ": delta bounds must be finite and >= 0");
  }
  Certificate c;
  if (!SolveAndNumber(A_C, S, psi, options, &c)) return c;
  const std::string warning = c.message;
  if (scalar) ApplyDisturbanceBound(delta_bound(0), &c);
  else ApplyDisturbanceBound(delta_bound, form, &c);
  c.bound = Certificate::Bound::kGiven;
  c.proof = "given global bound on delta (" + EtaFormToString(c.eta_form) + " form)";
  c.message = warning + "certified for the given disturbance bound: eps = " + Number(c.eps);
  return c;
}

namespace {

// λ_min(R), λ_max(R), φ and μ rounded outward (see RoundOutwardForVerification); false (and the
// status set) when λ_min(R) or φ does not survive the slack.
bool RoundLinearNumbers(const Eigen::MatrixXd& A_C, double relative_margin, Certificate* c) {
  if (c->R.size() == 0 || !(c->lambda_min_R > 0) || !(c->phi > 0)) return false;
  const Eigen::MatrixXd S_actual = -(A_C.transpose() * c->R + c->R * A_C + c->psi * c->R);
  Eigen::GeneralizedSelfAdjointEigenSolver<Eigen::MatrixXd> pencil(0.5 * (S_actual + S_actual.transpose()), c->R,
                                                                  Eigen::EigenvaluesOnly | Eigen::Ax_lBx);
  double phi = c->phi;
  if (pencil.info() == Eigen::Success) phi = std::min(phi, pencil.eigenvalues()(0));
  const double up = 1 + relative_margin, down = 1 - relative_margin;
  // Backward-stable symmetric eigensolvers err by about n·u·‖M‖ in absolute terms, i.e. by
  // n·u·κ(R) relative to λ_min(R): the relative margin alone is too thin once κ(R) ≳ 1e7
  // (tools/soak found stored λ_min(R) and φ that were provably false there). So absolute terms
  // are subtracted as well: 10·n·u·‖R‖ from λ_min(R), and the pencil solver's error
  // n·u·(‖S′‖ + |φ|·‖R‖)/λ_min(R) from φ (Frobenius norms bound the 2-norms). Measured by
  // tools/soak (4000 checks, seed 7): honest claims the verifier could not prove fell from 353 to
  // 42, verified ones rose from 1709 to 2058, and 1102 instead of 1019 loops got no certificate.
  // Adding the error of S′ itself (n·u·(2‖A_C‖ + ψ)‖R‖, a worst case for non-normal A_C) left 0
  // unproven but refused 1700 more loops that the verifier does prove.
  const double n_u = static_cast<double>(c->R.rows()) * std::numeric_limits<double>::epsilon();
  const double norm_R = c->R.norm();
  const double lambda_min_slack = 10 * n_u * norm_R;
  const double phi_slack = n_u * (S_actual.norm() + std::fabs(phi) * norm_R) / c->lambda_min_R;
  c->lambda_min_R = std::nextafter(c->lambda_min_R * down - lambda_min_slack, 0.0);
  c->lambda_max_R = std::nextafter(c->lambda_max_R * up, kInf);
  c->phi = std::nextafter(phi * down - phi_slack, 0.0);
  if (!(c->lambda_min_R > 0)) {
    c->certified = false;
    c->status = Certificate::Status::kNumericalFailure;
    c->message = "R is singular to working precision (lambda_min(R) is below the eigensolver's error "
                 "n*u*|R|): no bound of the form mu = lambda_max/lambda_min can be stored";
    return false;
  }
  if (!(c->phi > 0)) {
    c->certified = false;
    c->status = Certificate::Status::kNumericalFailure;
    c->message = "phi of the S that the stored R certifies is not positive beyond the eigensolver's "
                 "error n*u*(|S| + phi*|R|)/lambda_min(R)";
    return false;
  }
  // μ is a quotient of the rounded numbers; a relative 1e-12 covers the few roundings.
  c->mu = c->lambda_max_R / c->lambda_min_R * (1 + 1e-12);
  return true;
}

// " f2 " in an enclosure's detail as " f2 (d omega/dt) ": the component in the spec's names.
std::string CertificateNameComponents(const std::string& detail, const ClosedLoopModel& model) {
  std::string out;
  for (std::size_t k = 0; k < detail.size(); ++k) {
    out += detail[k];
    if (detail[k] != 'f' || (k > 0 && detail[k - 1] != ' ')) continue;
    std::size_t end = k + 1;
    while (end < detail.size() && std::isdigit(static_cast<unsigned char>(detail[end]))) ++end;
    if (end == k + 1 || (end < detail.size() && detail[end] != ' ')) continue;
    const std::size_t index = std::stoul(detail.substr(k + 1, end - k - 1));
    if (index < 1 || index > model.x.size()) continue;
    out += detail.substr(k + 1, end - k - 1) + " (d " + model.x[index - 1].get_name() + "/dt)";
    k = end - 1;
  }
  return out;
}

// The region part of CertifyClosedLoop on linear numbers already rounded outward by `margin`.
void CertifyRegion(const ClosedLoopModel& model, const RemainderBounder& bounder, const CertificateOptions& options,
                   double margin, const std::string& warning, Certificate* out) {
  Certificate& c = *out;
  c.certified = false;
  const double up = 1 + margin, down = 1 - margin;
  // The search decides η(c) < φc with η raised and φ lowered by the margin once more than the
  // stored numbers are, so the inequalities hold for the doubles written (not only before
  // rounding): stored η = up·λ_max δ̄²/ψ < down·φ·c ≤ φ c.
  const double phi_search = c.phi * down, lambda_max_search = c.lambda_max_R * up * up;
  DeltaBoundFunction independent;
  if (options.independent_bound) independent = options.independent_bound(c.R, c.lambda_min_R);
  const DeltaBoundFunction proof_bound = [&](double level) {
    DeltaBound designer = bounder.Prove(level);
    if (!independent || !designer.bounded) return designer;
    const DeltaBound verifier = independent(level);
    if (!verifier.bounded) return verifier;
    if (verifier.value > designer.value) {
      designer.detail += "; the verifier's enclosure " + Number(verifier.value) + " is larger and is used";
    }
    // With 1e-9 to spare over the verifier's, whichever bound is larger: the claim must not hinge
    // on the verifier's enclosure widths, which move with the expressions' term order from process
    // to process (3e-12 relative on the cart-pole, whose designer's bound, equal to the verifier's
    // up to those digits, was refuted by a `verify` run in another process).
    designer.value = std::max(designer.value, verifier.value * (1 + 1e-9));
    return designer;
  };
  // The certificate is for the unclipped law: no level where u* − Ke reaches an input bound.
  RegionOptions region = options.region;
  const double input_level = bounder.InputBoundLevel(margin);
  region.level_cap = std::min(region.level_cap, input_level);
  RegionResult proof, estimate;
  if (!(input_level > 0)) {
    c.status = Certificate::Status::kNoRegion;
    c.region_c = c.region_radius = 0.0;
    c.bound = Certificate::Bound::kIntervalProof;
    c.proof = "no level: the operating input u* lies on (or outside) an input bound";
    c.message = warning + "not certified: the operating input u* lies on or outside an input bound";
    return;
  }
  if (options.interval_proof) {
    proof = FindLargestRegion(proof_bound, phi_search, c.psi, c.lambda_min_R, lambda_max_search, region);
    if (proof.found) c.region_c_proof = proof.largest_c;
  }
  if (options.estimate) {
    estimate = FindLargestRegion([&](double level) { return bounder.Estimate(level, options.estimate_options); },
                                 phi_search, c.psi, c.lambda_min_R, lambda_max_search, region);
    if (estimate.found) c.region_c_estimate = estimate.largest_c;
  }

  const RegionResult* chosen = nullptr;
  if (proof.found) {
    chosen = &proof;
    c.bound = Certificate::Bound::kIntervalProof;
  } else if (estimate.found) {
    chosen = &estimate;
    c.bound = Certificate::Bound::kEstimate;
  }
  if (chosen == nullptr) {
    c.status = Certificate::Status::kNoRegion;
    c.region_c = 0.0;
    c.region_radius = 0.0;
    c.bound = options.interval_proof ? Certificate::Bound::kIntervalProof : Certificate::Bound::kEstimate;
    const RegionResult& scanned = options.interval_proof ? proof : estimate;
    c.proof = options.interval_proof ? "interval proof: " + proof.detail : "estimate: " + estimate.detail;
    c.message = warning + "not certified: eta(c) >= phi*c on every scanned level Omega_c";
    if (std::isfinite(scanned.min_eta_ratio)) {
      c.min_eta_ratio = scanned.min_eta_ratio;
      c.min_eta_ratio_c = scanned.min_eta_ratio_c;
      c.message += "; the smallest eta(c)/(phi*c) is " + Number(c.min_eta_ratio) + ", at c = " +
                   Number(c.min_eta_ratio_c) + " (a region needs it below 1)";
      // At the top of a scan cut short by the input bounds, the bounds are what stopped it.
      const double scan_top = lambda_max_search * region.radius_max * region.radius_max;
      if (input_level < scan_top && input_level <= options.region.level_cap &&
          scanned.min_eta_ratio_c >= input_level * (1 - 1e-9)) {
        c.message += "; that is the largest level on which u* - K e stays within the input bounds";
      } else if (!scanned.samples.empty() && !std::isfinite(scanned.samples.back().delta_bar)) {
        // The scan ended where the bound of delta_bar did: that, not the ratio, is what stopped it.
        c.message += "; above it delta_bar has no bound (" + CertificateNameComponents(scanned.detail, model) + ")";
      }
    }
    return;
  }
  const double lambda_min = c.lambda_min_R, lambda_max = c.lambda_max_R, phi = c.phi, psi = c.psi;
  // An upper bound from a product formed in long double (its exponent range keeps δ̄² of a nearly
  // linear plant out of the subnormals, where a double loses the relative accuracy the margin
  // covers), then widened; a positive bound is at least 1e-300, never a subnormal.
  const auto upper = [up](long double value) {
    if (!(value > 0)) return static_cast<double>(value);
    return std::max(static_cast<double>(value) * up, 1e-300);
  };
  c.region_c = chosen->region_c;
  c.region_radius = std::sqrt(c.region_c / lambda_max) * down;
  c.stay_radius = std::sqrt(c.region_c / lambda_min) * up;
  c.delta_bar = chosen->delta_bar;
  const long double delta_bar = c.delta_bar, attracting_delta_bar = chosen->attracting_delta_bar;
  c.eta = upper(lambda_max * delta_bar * delta_bar / psi);
  c.eps = upper(c.eta / (static_cast<long double>(lambda_min) * phi));
  c.ultimate_c = upper(c.eta / static_cast<long double>(phi));
  c.chain = chosen->chain;
  c.attracting_c = chosen->attracting_c;
  c.attracting_delta_bar = chosen->attracting_delta_bar;
  c.eps_attracting = upper(lambda_max * attracting_delta_bar * attracting_delta_bar /
                           (static_cast<long double>(psi) * lambda_min * phi));
  c.final_radius = std::sqrt(c.attracting_c / lambda_min) * up;
  c.finite_time = chosen->finite_time * up;
  // The box's half-widths from the designer's R⁻¹, whose relative error grows like n·u·κ(R).
  const double kappa = lambda_max / lambda_min;
  const double box_up = up + 10 * static_cast<double>(c.R.rows()) * std::numeric_limits<double>::epsilon() * kappa;
  c.final_box = bounder.BoxHalfWidths(c.attracting_c) * box_up;
  std::ostringstream text;
  if (c.bound == Certificate::Bound::kIntervalProof) {
    text << "interval proof (Boost.Interval enclosures of every d2 f_i/dz_a dz_b over the box around Omega_c"
         << (independent ? ", and the independent verifier's Arb enclosure where it is larger" : "")
         << "): " << proof_bound(c.region_c).detail << "; " << chosen->detail;
  } else {
    text << "ESTIMATE, not a proof (NLopt global maximisation of |delta| over Omega_c): "
         << bounder.Estimate(c.region_c, options.estimate_options).detail << "; " << chosen->detail;
    if (options.interval_proof) text << "; interval proof failed: " << proof.detail;
  }
  c.proof = text.str();
  std::ostringstream message;
  if (c.bound == Certificate::Bound::kIntervalProof) {
    c.status = Certificate::Status::kCertified;
    c.certified = true;
    message << warning << "certified on Omega_c = {e'Re <= " << Number(c.region_c)
            << "} (ball radius " << Number(c.region_radius)
            << ") by interval proof: level bound eps_c = " << Number(c.eps) << ", ultimate level "
            << Number(c.ultimate_c) << "; reaches level " << Number(c.attracting_c) << " within "
            << Number(c.finite_time) << " " << options.time_unit
            << " (finite-time bound eps_T = " << Number(c.eps_attracting) << ")";
    if (chosen->limited_by_cap) message << "; region limited by the input bounds (the law must not clip inside it)";
    else if (chosen->limited_by_search) message << "; region limited by the scanned range";
    if (c.region_c_estimate > 0.0) message << "; estimate suggests c up to " << Number(c.region_c_estimate);
  } else {
    c.status = Certificate::Status::kEstimateOnly;
    message << warning << "not certified: only the optimised estimate of delta_bar (not a proof) finds a region, "
            << "Omega_c = {e'Re <= " << Number(c.region_c) << "}; the interval proof finds none";
  }
  c.message = message.str();
}

}  // namespace

void RoundOutwardForVerification(const Eigen::MatrixXd& A_C, Certificate* c, double relative_margin) {
  if (!RoundLinearNumbers(A_C, relative_margin, c)) return;
  if (c->eta_form == EtaForm::kNorm && std::isfinite(c->delta_bar)) {
    c->eta = c->lambda_max_R * c->delta_bar * c->delta_bar / c->psi * (1 + 1e-12);
    c->eps = c->eta / (c->lambda_min_R * c->phi) * (1 + 1e-12);
  }
}

verify::CertificateClaim LinearClaimOf(const Certificate& c) {
  verify::CertificateClaim claim;
  claim.psi = c.psi;
  claim.R = c.R;
  claim.r_lo = c.lambda_min_R;
  claim.r_hi = c.lambda_max_R;
  claim.phi_lo = c.phi;
  claim.mu = c.mu;
  if (c.bound == Certificate::Bound::kGiven && std::isfinite(c.delta_bar)) {
    claim.delta_bar = c.delta_bar;
    claim.eps = c.eps;
  }
  return claim;
}

verify::VerificationReport ProveLinearCertificate(const Eigen::MatrixXd& A_C, Certificate* certificate,
                                                  const CertificateProver& prove) {
  const Certificate original = *certificate;
  verify::VerificationReport report;
  for (double margin : {1e-9, 1e-6, 1e-3}) {
    *certificate = original;
    RoundOutwardForVerification(A_C, certificate, margin);
    if (certificate->status == Certificate::Status::kNumericalFailure) {
      report = verify::VerificationReport{};
      report.Add({"rounding", verify::Outcome::kUnproven, certificate->message, verify::Stage::kLinear, {}});
      report.Conclude();
      break;
    }
    report = prove(*certificate);
    certificate->verification = report.BriefReport();
    if (report.verified()) return report;
  }
  if (certificate->certified) {
    certificate->certified = false;
    certificate->status = Certificate::Status::kNotProvable;
    certificate->message = "not provable at working precision: " + report.BriefReport();
  }
  return report;
}

Certificate CertifyClosedLoop(const ClosedLoopModel& model, const CertificateOptions& options) {
  return CertifyClosedLoop(model, Eigen::MatrixXd::Identity(model.A_C.rows(), model.A_C.rows()), options);
}

namespace {

// The start of a certificate from one R: its linear numbers and, for a robust model, the branch and
// bound of φ_P over the box (with how long it took, and how a common R was found, when it was).
struct LinearStart {
  Certificate base;
  std::optional<RobustLinearBound> robust_linear;
  double linear_seconds = 0.0;
  std::optional<CommonLyapunovRecord> common;
  std::string common_failure;  // why the search for a common R found none ("" when not searched)
};

double SecondsSince(std::chrono::steady_clock::time_point since) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - since).count();
}

// A common R from the semidefinite search (common_lyapunov.hpp), re-solved from the S it solves at
// the nominal parameters (positive definite: the nominal point is in the box), so that the claim
// keeps its shape A_CᵀR + RA_C + ψR = −S, and proven over the box. False, with only
// start->common_failure set, when the search or the proof fails.
bool CommonLyapunovStart(const ClosedLoopModel& model, const CertificateOptions& options, double psi,
                         const std::string& reason, LinearStart* start) {
  std::string* failure = &start->common_failure;
  CommonLyapunovOptions search;
  search.psi_free = options.psi == 0.0;
  search.cutting_rounds = options.common_cutting_rounds;
  search.linear = options.robust_linear;
  const CommonLyapunovResult found = SearchCommonLyapunov(model, psi, search);
  if (!found.found) {
    *failure = found.message;
    return false;
  }
  const Eigen::MatrixXd S_common = -(model.A_C.transpose() * found.R + found.R * model.A_C + found.psi * found.R);
  Certificate again;
  if (!SolveAndNumber(model.A_C, 0.5 * (S_common + S_common.transpose()), found.psi, options.lyapunov, &again)) {
    *failure = "the common R of the semidefinite program: " + again.message;
    return false;
  }
  const auto proving = std::chrono::steady_clock::now();
  RobustLinearBound proof = BoundRobustLinear(model, again.R, again.psi, model.parameters, options.robust_linear);
  const double seconds = SecondsSince(proving);
  if (!(proof.bounded && proof.phi_lower > 0)) {
    *failure = "the common R of the semidefinite program, re-solved from its S, was not proven over the box";
    return false;
  }
  again.S_rule = "a common Lyapunov function of the parameter box, from a semidefinite program over " +
                 std::to_string(found.record.samples) + " points of it (" + reason + ")";
  start->base = std::move(again);
  start->robust_linear = std::move(proof);
  start->linear_seconds = seconds;
  start->common = found.record;
  failure->clear();
  return true;
}

// The rest of CertifyClosedLoop from one start: the rounding, the region, and the prover's loop.
Certificate CertifyFrom(const ClosedLoopModel& model, const CertificateOptions& options, const LinearStart& start) {
  const Certificate& base = start.base;
  const std::optional<RobustLinearBound>& robust_linear = start.robust_linear;
  const double linear_seconds = start.linear_seconds;
  const std::optional<CommonLyapunovRecord>& common = start.common;
  const std::string& common_failure = start.common_failure;
  const std::string warning = base.message;
  const RemainderBounder bounder(model, base.R);
  double margin = options.relative_margin;
  Certificate c;
  for (int attempt = 0;; ++attempt) {
    c = base;
    if (!RoundLinearNumbers(model.A_C, margin, &c)) return c;
    if (robust_linear) {
      c.robust = RobustRecord{model.parameters, c.phi, *robust_linear, bounder.ResidualNormUpper(),
                              linear_seconds, common, std::nullopt, std::nullopt};
      if (const EquilibriumEnclosure* e = bounder.Equilibrium()) {
        c.robust->equilibrium = MovingEquilibriumRecord{e->lower, e->upper, e->displacement};
      }
      const double phi_robust = robust_linear->phi_lower * (1 - std::max(margin, 1e-6));
      if (!robust_linear->bounded || !(phi_robust > 0)) {
        c.status = Certificate::Status::kNoRegion;
        c.certified = false;
        c.region_c = c.region_radius = 0.0;
        c.bound = Certificate::Bound::kIntervalProof;
        c.proof = "robust linear part: " + (robust_linear->bounded ? std::string("lambda_min(S'(p), R) <= 0 on the box")
                                                                   : robust_linear->detail);
        std::string at;
        for (Eigen::Index k = 0; k < robust_linear->worst_point.size(); ++k) {
          at += (k ? ", " : "") + Number(robust_linear->worst_point(k));
        }
        std::string why;
        if (!robust_linear->bounded) {
          why = robust_linear->detail;
        } else if (!(robust_linear->phi_upper > 0)) {
          why = "-(A_C(p)'R + R A_C(p) + psi R) is not positive definite for every p: lambda_min(S'(p), R) = " +
                Number(robust_linear->phi_upper) + " at p = (" + at + ")";
        } else {
          why = "-(A_C(p)'R + R A_C(p) + psi R) > 0 could not be proven for every p: the bound after " +
                std::to_string(robust_linear->boxes) + " sub-boxes is " + Number(robust_linear->phi_lower) +
                ", the smallest value found " + Number(robust_linear->phi_upper) + " at p = (" + at + ")";
        }
        if (!common_failure.empty()) why += "; the search for a common R: " + common_failure;
        c.message = warning + "not certified over the parameter box (" + DescribeParameterBox(model.parameters) + "): " + why;
        return c;  // φ stays the nominal one: what the stored R proves at the nominal parameters
      }
      c.phi = std::min(c.phi, phi_robust);
    }
    CertifyRegion(model, bounder, options, margin, warning, &c);
    if (c.robust && c.certified) {
      c.message += "; for every parameter in the box " + DescribeParameterBox(model.parameters) +
                   " (phi over the box " + Number(c.phi) + ", at the nominal parameters " + Number(c.robust->phi_nominal) + ")";
      if (c.robust->equilibrium) {
        c.message += ", about the closed loop's own equilibrium x_e(p), |x_e(p) - x*| <= " +
                     Number(c.robust->equilibrium->displacement) + " (Omega_c and the ultimate bound are centred there)";
      }
    }
    if (!options.prove) return c;
    const verify::VerificationReport report = options.prove(c);
    c.verification = report.BriefReport();
    if (report.verified()) return c;
    if (!c.certified) {
      // Nothing is claimed about a region, but the linear numbers written must still be true: a
      // refuted λ bound or φ (κ(R) ≳ 1e8) gets wider margins like a certified claim.
      const bool linear_refuted = report.verdict == verify::VerificationReport::Verdict::kRefuted &&
                                  (report.first_failure_stage == verify::Stage::kLinear ||
                                   report.first_failure_stage == verify::Stage::kInput);
      if (!linear_refuted || attempt + 1 >= options.prove_attempts || margin * 1000 >= 0.1) return c;
      margin *= 1000;
      continue;
    }
    // A document that disagrees with its spec is not a matter of margins.
    if (report.first_failure_stage == verify::Stage::kConsistency || attempt + 1 >= options.prove_attempts ||
        margin * 1000 >= 0.1) {
      c.certified = false;
      c.status = Certificate::Status::kNotProvable;
      c.message = warning + "not provable at working precision (margins up to " + Number(margin) +
                  "): the independent verifier says " + report.BriefReport();
      return c;
    }
    margin *= 1000;
  }
}

}  // namespace

Certificate CertifyClosedLoop(const ClosedLoopModel& model, const Eigen::MatrixXd& S,
                              const CertificateOptions& options) {
  const char* fn = "CertifyClosedLoop";
  model.Validate();
  std::string error;
  if (!options.IsValid(&error)) throw PreconditionError(std::string(fn) + ": " + error);
  if (options.eta_form != EtaForm::kNorm) {
    throw PreconditionError(std::string(fn) + ": models support eta_form = norm only");
  }
  const Eigen::Index n = model.A_C.rows();
  CheckSquare(fn, "S", S, n);

  double psi = options.psi;
  if (psi == 0.0) {
    const double alpha = Eigen::EigenSolver<Eigen::MatrixXd>(model.A_C, false).eigenvalues().real().maxCoeff();
    if (!(alpha < 0.0)) {
      Certificate c;
      c.S = S;
      c.psi_max = -2.0 * alpha;
      c.status = Certificate::Status::kNoSolution;
      c.message = "no certificate: A_C has an eigenvalue with real part " + Number(alpha) +
                  " >= 0, so no psi > 0 is admissible";
      return c;
    }
    psi = -alpha;  // half of psi_max = -2 alpha
  }
  LinearStart start;
  if (!SolveAndNumber(model.A_C, S, psi, options.lyapunov, &start.base)) return start.base;
  // The robust form: φ_P over the parameter box bounds φ from below (robust_certificate.hpp). When
  // the R of S is not proven there, a semidefinite program proposes a common R (common_lyapunov.hpp).
  if (!model.robust()) return CertifyFrom(model, options, start);
  const auto started = std::chrono::steady_clock::now();
  start.robust_linear = BoundRobustLinear(model, start.base.R, start.base.psi, model.parameters, options.robust_linear);
  start.linear_seconds = SecondsSince(started);
  const bool linear_holds = start.robust_linear->bounded && start.robust_linear->phi_lower > 0;
  if (options.common_lyapunov == CertificateOptions::CommonSearch::kOff) return CertifyFrom(model, options, start);
  if (!linear_holds) {
    CommonLyapunovStart(model, options, start.base.psi, "the R of the spec's S is not proven there", &start);
    return CertifyFrom(model, options, start);
  }
  // The R of S holds on the box but may prove no region there; another R may.
  Certificate c = CertifyFrom(model, options, start);
  if (c.certified || options.common_lyapunov != CertificateOptions::CommonSearch::kWhenNotCertified ||
      (c.status != Certificate::Status::kNoRegion && c.status != Certificate::Status::kEstimateOnly)) {
    return c;
  }
  LinearStart other;
  if (!CommonLyapunovStart(model, options, start.base.psi, "the R of the spec's S proves no region there", &other)) {
    return c;
  }
  Certificate with_common = CertifyFrom(model, options, other);
  return with_common.certified ? with_common : c;
}

}  // namespace stabilis::certify
