#include "stabilis/certify/shape_search.hpp"

#include <fmt/core.h>

#include <chrono>
#include <cmath>

#include "stabilis/certify/common_lyapunov.hpp"

namespace stabilis::certify {
namespace {

int StatusRank(const Certificate& c) {
  if (c.certified) return 3;
  switch (c.status) {
    case Certificate::Status::kEstimateOnly: return 2;
    case Certificate::Status::kNoRegion:
    case Certificate::Status::kNotProvable: return 1;
    default: return 0;
  }
}

ShapeCandidate Summary(const Certificate& c, const std::string& rule, double decay) {
  ShapeCandidate s;
  s.rule = rule;
  s.decay = decay;
  s.kappa = c.lambda_min_R > 0 ? c.lambda_max_R / c.lambda_min_R : 0.0;
  s.status = CertificateStatusToString(c.status);
  s.region_c = c.certified ? c.region_c : 0.0;
  s.region_radius = c.certified ? c.region_radius : 0.0;
  s.stay_radius = c.certified ? c.stay_radius : 0.0;
  return s;
}

// Better: a higher status, then (both certified) a larger ball.
bool Better(const Certificate& a, const Certificate& b) {
  if (StatusRank(a) != StatusRank(b)) return StatusRank(a) > StatusRank(b);
  return a.certified && a.region_radius > b.region_radius;
}

}  // namespace

ShapeSearchResult OptimizeCertificateShape(const ClosedLoopModel& model, const CertificateOptions& options,
                                           const ShapeSearchOptions& search) {
  const auto start = std::chrono::steady_clock::now();
  const int n = static_cast<int>(model.A_C.rows());
  ShapeSearchResult result;
  result.certificate = CertifyClosedLoop(model, Eigen::MatrixXd::Identity(n, n), options);
  result.certificate.S_rule = "S = I";
  result.search.candidates.push_back(Summary(result.certificate, "S = I", 0.0));
  const Certificate baseline = result.certificate;
  const double psi = baseline.psi, psi_max = baseline.psi_max;
  if (baseline.status != Certificate::Status::kNoSolution && psi > 0 && psi_max > psi) {
    for (double f : search.decay_fractions) {
      if (!(f > 0 && f < 1)) continue;
      const double decay = f * (psi_max - psi);
      const LyapunovLmiSolution sdp = MinimiseLyapunovCondition({model.A_C}, psi + decay);
      const std::string rule = fmt::format(
          "S = -(A_C'R + R A_C + psi R) of the best-conditioned R with decay {:.4g} beyond psi "
          "(semidefinite program; {:.0f}% of psi_max - psi)",
          decay, 100 * f);
      if (!sdp.solved) {
        ShapeCandidate failed;
        failed.rule = rule + ": the program did not solve (" + sdp.status + ")";  // status "" says so
        failed.decay = decay;
        result.search.candidates.push_back(failed);
        continue;
      }
      const Eigen::MatrixXd R = 0.5 * (sdp.R + sdp.R.transpose());
      Eigen::MatrixXd S = -(model.A_C.transpose() * R + R * model.A_C + psi * R);
      S = 0.5 * (S + S.transpose());
      CertificateOptions o = options;
      o.psi = psi;
      // The proof decides; the optimised estimate of δ̄ (its fallback, and most of a certification's
      // time) is left to S = I, whose certificate stays when no candidate proves a region.
      o.estimate = false;
      Certificate c = CertifyClosedLoop(model, S, o);
      c.S_rule = rule;
      result.search.candidates.push_back(Summary(c, rule, decay));
      if (Better(c, result.certificate)) {
        result.certificate = std::move(c);
        result.search.chosen = static_cast<int>(result.search.candidates.size()) - 1;
      }
    }
  }
  const ShapeCandidate& base = result.search.candidates.front();
  const ShapeCandidate& chosen = result.search.candidates[static_cast<std::size_t>(result.search.chosen)];
  result.search.radius_gain = base.region_radius > 0 ? chosen.region_radius / base.region_radius : 0.0;
  result.search.seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  result.certificate.shape_search = result.search;
  return result;
}

}  // namespace stabilis::certify
