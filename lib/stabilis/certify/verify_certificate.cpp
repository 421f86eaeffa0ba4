#include "stabilis/certify/verify_certificate.hpp"

#include "stabilis/model/error.hpp"

#include <cln/rational.h>

#include <algorithm>
#include <cmath>
#include <functional>
#include <sstream>

#include "stabilis/certify/verify_internal/enclosure.hpp"
#include "stabilis/certify/verify_internal/rational.hpp"
#include "stabilis/certify/verify_internal/rational_matrix.hpp"

namespace stabilis::certify::verify {
namespace {

using internal::RationalMatrix;

std::string Num(double x) {
  std::ostringstream text;
  text.precision(17);
  text << x;
  return text.str();
}

// The exact data of one verification.
struct ExactData {
  RationalMatrix A;  // A_C
  RationalMatrix R;
  cln::cl_RA psi;
  cln::cl_RA r_lo, r_hi, phi_lo;
};

// x·R + y·I
RationalMatrix ExactAffine(const RationalMatrix& R, const cln::cl_RA& x, const cln::cl_RA& y) {
  RationalMatrix m(R.rows, R.cols);
  for (int i = 0; i < R.rows; ++i) {
    for (int j = 0; j < R.cols; ++j) m(i, j) = x * R(i, j);
    m(i, i) = m(i, i) + y;
  }
  return m;
}

// A positive multiple of S′ − φR = −(A_CᵀR + R A_C + ψR) − φR, in integers: with
// R = R_int/L_R, A_C = A_int/L_A and ψ + φ = s_num/s_den, it is
// L_R·L_A·s_den·(S′ − φR) = −s_den·(P + Pᵀ) − s_num·L_A·R_int,  P = R_int·A_int.
internal::IntegerMatrix ExactShiftedResidual(const ExactData& d, const cln::cl_RA& phi) {
  const int n = d.R.rows;
  cln::cl_I L_A;
  const internal::IntegerMatrix R = internal::ScaledToIntegers(d.R);
  const internal::IntegerMatrix A = internal::ScaledToIntegers(d.A, &L_A);
  internal::IntegerMatrix P(n);
  for (int i = 0; i < n; ++i) {
    for (int k = 0; k < n; ++k) {
      const cln::cl_I& r = R(i, k);
      if (cln::zerop(r)) continue;
      for (int j = 0; j < n; ++j) {
        if (!cln::zerop(A(k, j))) P(i, j) = P(i, j) + r * A(k, j);
      }
    }
  }
  const cln::cl_RA s = d.psi + phi;
  const cln::cl_I s_den = cln::denominator(s);
  const cln::cl_I s_num_LA = cln::numerator(s) * L_A;
  internal::IntegerMatrix m(n);
  for (int i = 0; i < n; ++i) {
    for (int j = 0; j < n; ++j) m(i, j) = -(s_den * (P(i, j) + P(j, i)) + s_num_LA * R(i, j));
  }
  return m;
}

CheckResult ExactDefiniteness(std::string name, const internal::IntegerMatrix& m,
                              bool semidefinite) {
  std::string reason;
  const int failed = internal::BareissFirstFailure(m, semidefinite, &reason);
  CheckResult c{std::move(name), failed < 0 ? Outcome::kProven : Outcome::kDisproven, "", Stage::kLinear, {}};
  c.detail = failed < 0 ? std::string("exact LDL': all ") + std::to_string(m.n) + " pivots " +
                              (semidefinite ? ">= 0" : "> 0")
                        : "exact LDL': " + reason;
  return c;
}

CheckResult ExactDefiniteness(std::string name, const RationalMatrix& m, bool semidefinite) {
  return ExactDefiniteness(std::move(name), internal::ScaledToIntegers(m), semidefinite);
}

CheckResult RigorousDefiniteness(std::string name, const internal::IntervalMatrix& x) {
  const internal::MidRad m = internal::ToMidRad(x);
  const DefinitenessResult r = ProvePositiveDefiniteRigorous(m.mid, m.radius);
  return CheckResult{std::move(name), r.outcome, r.detail, Stage::kLinear, {}};
}

CheckResult Fact(std::string name, bool holds, std::string detail) {
  return CheckResult{std::move(name), holds ? Outcome::kProven : Outcome::kDisproven, std::move(detail),
                     Stage::kLinear, {}};
}

// `check` about the given design.json fields.
CheckResult About(CheckResult check, std::vector<std::string> fields, Stage stage = Stage::kLinear) {
  check.fields = std::move(fields);
  check.stage = stage;
  return check;
}

double RoundUp(const cln::cl_RA& q) { return internal::Enclose(q).hi; }

}  // namespace

bool VerifyOptions::IsValid(std::string* error) const {
  if (exact_max_n < 0) {
    *error = "VerifyOptions::exact_max_n = " + std::to_string(exact_max_n) + " must be >= 0";
    return false;
  }
  if (robust_max_boxes < 1) {
    *error = "VerifyOptions::robust_max_boxes = " + std::to_string(robust_max_boxes) + " must be >= 1";
    return false;
  }
  if (decrease_max_boxes < 1) {
    *error = "VerifyOptions::decrease_max_boxes = " + std::to_string(decrease_max_boxes) + " must be >= 1";
    return false;
  }
  if (decrease_shell_max_boxes < 1 || decrease_shell_max_boxes_ceiling < 1) {
    *error = "VerifyOptions::decrease_shell_max_boxes = " + std::to_string(decrease_shell_max_boxes) +
             " and decrease_shell_max_boxes_ceiling = " + std::to_string(decrease_shell_max_boxes_ceiling) +
             " must be >= 1";
    return false;
  }
  return true;
}

int VerifyOptions::DecreaseShellBoxesFor(int n) const {
  long boxes = decrease_shell_max_boxes;
  for (int k = 4; k < n && boxes < decrease_shell_max_boxes_ceiling; ++k) boxes *= 2;
  return static_cast<int>(std::max<long>(decrease_shell_max_boxes, std::min<long>(boxes, decrease_shell_max_boxes_ceiling)));
}

std::string VerdictToString(VerificationReport::Verdict verdict) {
  switch (verdict) {
    case VerificationReport::Verdict::kVerified: return "VERIFIED";
    case VerificationReport::Verdict::kRefuted: return "REFUTED";
    case VerificationReport::Verdict::kNotProven: return "NOT PROVEN";
    case VerificationReport::Verdict::kNotCertified: return "NOT CERTIFIED";
  }
  return "REFUTED";
}

std::string StageToString(Stage stage) {
  switch (stage) {
    case Stage::kInput: return "input";
    case Stage::kConsistency: return "consistency";
    case Stage::kLinear: return "linear";
    case Stage::kNonlinear: return "nonlinear";
    case Stage::kRegion: return "region";
    case Stage::kChain: return "chain";
    case Stage::kSampled: return "sampled";
  }
  return "input";
}

void VerificationReport::Add(CheckResult check) {
  // The verdict rests on the first disproven check, or else on the first unproven one.
  const bool replaces = !check.passed() && (first_failure.empty() || (check.outcome == Outcome::kDisproven &&
                                                                      first_failure_outcome_ != Outcome::kDisproven));
  if (replaces) {
    first_failure = check.name + ": " + check.detail;
    first_failure_fields = check.fields;
    first_failure_stage = check.stage;
    first_failure_outcome_ = check.outcome;
  }
  checks.push_back(std::move(check));
}

void VerificationReport::Conclude(bool claims_certificate) {
  bool disproven = false, unproven = false;
  for (const CheckResult& c : checks) {
    disproven |= c.outcome == Outcome::kDisproven;
    unproven |= c.outcome == Outcome::kUnproven;
  }
  if (disproven) verdict = Verdict::kRefuted;
  else if (!claims_certificate) verdict = Verdict::kNotCertified;
  else if (unproven) verdict = Verdict::kNotProven;
  else verdict = Verdict::kVerified;
}

std::string VerificationReport::BriefReport() const {
  if (verified()) return "VERIFIED (" + MethodToString(method) + ")";
  if (verdict == Verdict::kNotCertified && first_failure.empty()) {
    return "NOT CERTIFIED: the design claims no certified region";
  }
  return VerdictToString(verdict) + ": " + first_failure;
}

std::string VerificationReport::FullReport() const {
  std::string text = BriefReport() + "\n";
  for (const CheckResult& c : checks) {
    text += "  [" + OutcomeToString(c.outcome) + "] " + c.name + ": " + c.detail + "\n";
  }
  for (const std::string& note : notes) text += "  note: " + note + "\n";
  return text;
}

VerificationReport VerifyCertificate(const Eigen::MatrixXd& A_C, const CertificateClaim& claim,
                                     const VerifyOptions& options) {
  if (!A_C.allFinite()) {
    VerificationReport report;
    report.Add(About(Fact("finite input", false, "A_C has a NaN or infinite entry"), {"closed_loop.A_C"},
                     Stage::kInput));
    report.Conclude();
    return report;
  }
  return VerifyCertificate(ExactMatrix::FromDouble(A_C), claim, options);
}

VerificationReport VerifyCertificate(const ExactMatrix& A_C, const CertificateClaim& claim,
                                     const VerifyOptions& options) {
  std::string error;
  if (!options.IsValid(&error)) throw PreconditionError("VerifyCertificate: " + error);
  const int n = A_C.rows();
  if (n == 0 || A_C.cols() != n || !A_C.IsRational()) {
    throw PreconditionError("VerifyCertificate: expected a square rational A_C with n >= 1, got " +
                             std::to_string(A_C.rows()) + "x" + std::to_string(A_C.cols()));
  }
  if (claim.R.rows() != n || claim.R.cols() != n) {
    throw PreconditionError("VerifyCertificate: expected R of size " + std::to_string(n) + "x" +
                             std::to_string(n) + ", got " + std::to_string(claim.R.rows()) + "x" +
                             std::to_string(claim.R.cols()));
  }
  if (claim.psi_exact && !claim.psi_exact->is_rational()) {
    throw PreconditionError("VerifyCertificate: expected an exact rational psi");
  }

  VerificationReport report;
  bool exact = options.method == VerifyOptions::MethodChoice::kExact ||
               (options.method == VerifyOptions::MethodChoice::kAuto && n <= options.exact_max_n);
  report.method = exact ? Method::kExact : Method::kRigorous;
  auto add = [&report](CheckResult c, std::vector<std::string> fields, Stage stage = Stage::kLinear) {
    report.Add(About(std::move(c), std::move(fields), stage));
  };
  auto finish = [&report]() {
    report.Conclude();
    return report;
  };
  const std::string R = "certificate.R", psi_field = "certificate.psi", r_lo_field = "certificate.lambda_min_R",
                    r_hi_field = "certificate.lambda_max_R", phi_field = "certificate.phi",
                    k_field = "controller.K";

  // Well-formed numbers first: nothing below is meaningful without them.
  bool finite = claim.R.allFinite() && std::isfinite(claim.psi) && std::isfinite(claim.r_lo) &&
                std::isfinite(claim.r_hi) && std::isfinite(claim.phi_lo);
  for (const auto* x : {&claim.mu, &claim.delta_bar, &claim.eps})
    finite = finite && (!*x || std::isfinite(**x));
  add(Fact("finite input", finite, finite ? "all numbers finite" : "a NaN or infinite number in the claim"),
      {R, psi_field, r_lo_field, r_hi_field, phi_field, "certificate.mu", "certificate.delta_bar", "certificate.eps"},
      Stage::kInput);
  if (!finite) return finish();
  const bool symmetric = (claim.R.array() == claim.R.transpose().array()).all();
  add(Fact("R symmetric", symmetric, symmetric ? "R = R' exactly as stored" : "R != R' as stored"), {R},
      Stage::kInput);

  ExactData d;
  d.A = internal::ToRationalMatrix(A_C);
  d.R = internal::ToRationalMatrix(ExactMatrix::FromDouble(claim.R));
  d.psi = claim.psi_exact ? internal::ToRational(*claim.psi_exact)
                          : internal::RationalFromDouble(claim.psi);
  d.r_lo = internal::RationalFromDouble(claim.r_lo);
  d.r_hi = internal::RationalFromDouble(claim.r_hi);
  d.phi_lo = internal::RationalFromDouble(claim.phi_lo);

  add(Fact("psi > 0", cln::plusp(d.psi), "psi = " + Num(internal::Enclose(d.psi).lo)), {psi_field}, Stage::kInput);
  add(Fact("r_lo > 0", cln::plusp(d.r_lo), "r_lo = " + Num(claim.r_lo)), {r_lo_field}, Stage::kInput);
  add(Fact("phi_lo > 0", cln::plusp(d.phi_lo), "phi_lo = " + Num(claim.phi_lo)), {phi_field}, Stage::kInput);
  if (!report.first_failure.empty()) return finish();  // the matrix checks assume R = Rᵀ, ψ > 0

  const std::string lmin = "lambda_min(R) >= r_lo", lmax = "lambda_max(R) <= r_hi";
  const std::string spd = "S' > 0", phi = "phi >= phi_lo";
  if (exact) {
    add(ExactDefiniteness(lmin, ExactAffine(d.R, 1, -d.r_lo), true), {R, r_lo_field});
    add(ExactDefiniteness(lmax, ExactAffine(d.R, -1, d.r_hi), true), {R, r_hi_field});
    add(ExactDefiniteness(spd, ExactShiftedResidual(d, 0), false), {R, psi_field, k_field});
    add(ExactDefiniteness(phi, ExactShiftedResidual(d, d.phi_lo), true), {R, psi_field, phi_field, k_field});
  } else {
    Eigen::MatrixXd A_lo(n, n), A_hi(n, n);
    for (int i = 0; i < n; ++i) {
      for (int j = 0; j < n; ++j) {
        const internal::DoubleEnclosure e = internal::Enclose(d.A(i, j));
        A_lo(i, j) = e.lo;
        A_hi(i, j) = e.hi;
      }
    }
    const internal::DoubleEnclosure psi = internal::Enclose(d.psi);
    add(RigorousDefiniteness(lmin, internal::EncloseSignedShift(claim.R, 1.0, -claim.r_lo)), {R, r_lo_field});
    add(RigorousDefiniteness(lmax, internal::EncloseSignedShift(claim.R, -1.0, claim.r_hi)), {R, r_hi_field});
    add(RigorousDefiniteness(
            spd, internal::EncloseShiftedLyapunovResidual(A_lo, A_hi, claim.R, psi.lo, psi.hi, 0.0)),
        {R, psi_field, k_field});
    add(RigorousDefiniteness(phi, internal::EncloseShiftedLyapunovResidual(A_lo, A_hi, claim.R, psi.lo, psi.hi,
                                                                           claim.phi_lo)),
        {R, psi_field, phi_field, k_field});
  }

  // Derived numbers: exact rationals, compared exactly, printed rounded up.
  const cln::cl_RA mu_bound = d.r_hi / d.r_lo;
  report.bounds.r_lo = claim.r_lo;
  report.bounds.r_hi = claim.r_hi;
  report.bounds.phi_lo = claim.phi_lo;
  report.bounds.mu_upper = RoundUp(mu_bound);
  if (claim.mu) {
    const bool ok = internal::RationalFromDouble(*claim.mu) >= mu_bound;
    add(Fact("mu <= claimed", ok,
             (ok ? "proven mu <= r_hi/r_lo <= "
                 : "overstated: claimed mu = " + Num(*claim.mu) + " < proven bound ") +
                 Num(report.bounds.mu_upper) + (ok ? " <= claimed " + Num(*claim.mu) : "")),
        {"certificate.mu", r_lo_field, r_hi_field});
  }
  if (claim.eps && !claim.delta_bar) {
    add(Fact("eps <= claimed", false, "eps is claimed but delta_bar is not given"), {"certificate.eps"},
        Stage::kRegion);
  } else if (claim.delta_bar && *claim.delta_bar < 0.0) {
    add(Fact("eps <= claimed", false, "delta_bar = " + Num(*claim.delta_bar) + " must be >= 0"),
        {"certificate.delta_bar"}, Stage::kRegion);
  } else if (claim.delta_bar) {
    const cln::cl_RA delta = internal::RationalFromDouble(*claim.delta_bar);
    const cln::cl_RA eps_bound = d.r_hi * delta * delta / (d.psi * d.r_lo * d.phi_lo);
    report.bounds.eps_upper = RoundUp(eps_bound);
    if (claim.eps) {
      const bool ok = internal::RationalFromDouble(*claim.eps) >= eps_bound;
      add(Fact("eps <= claimed", ok,
               (ok ? "proven eps <= r_hi*delta_bar^2/(psi*r_lo*phi_lo) <= "
                   : "overstated: claimed eps = " + Num(*claim.eps) + " < proven bound ") +
                   Num(*report.bounds.eps_upper) + (ok ? " <= claimed " + Num(*claim.eps) : "")),
          {"certificate.eps", "certificate.delta_bar", psi_field, r_lo_field, r_hi_field, phi_field}, Stage::kRegion);
    }
  }
  return finish();
}

}  // namespace stabilis::certify::verify
