#include "stabilis/certify/shape_search.hpp"

#include <fmt/core.h>

#include <algorithm>
#include <cmath>

#include "stabilis/certify/common_lyapunov.hpp"
#include "stabilis/model/error.hpp"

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

Certificate OptimizeCertificateShape(const ClosedLoopModel& model, const CertificateOptions& options,
                                     const ShapeSearchOptions& shapes) {
  const int n = static_cast<int>(model.A_C.rows());
  Certificate best = CertifyClosedLoop(model, Eigen::MatrixXd::Identity(n, n), options);
  best.S_rule = "S = I";
  ShapeSearch search;
  search.candidates.push_back(Summary(best, "S = I", 0.0));
  const double psi = best.psi, psi_max = best.psi_max;
  if (best.status != Certificate::Status::kNoSolution && psi > 0 && psi_max > psi) {
    for (double f : shapes.decay_fractions) {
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
        search.candidates.push_back(failed);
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
      // The candidate is this R or nothing: S = I's certificate has had the common-R search of a
      // robust model already, and a search here would replace the R the rule names.
      o.common_lyapunov = CertificateOptions::CommonSearch::kOff;
      Certificate c = CertifyClosedLoop(model, S, o);
      c.S_rule = rule;
      search.candidates.push_back(Summary(c, rule, decay));
      if (Better(c, best)) {
        best = std::move(c);
        search.chosen = static_cast<int>(search.candidates.size()) - 1;
      }
    }
  }
  const ShapeCandidate& base = search.candidates.front();
  const ShapeCandidate& chosen = search.candidates[static_cast<std::size_t>(search.chosen)];
  search.radius_gain = base.region_radius > 0 ? chosen.region_radius / base.region_radius : 0.0;
  best.shape_search = std::move(search);
  return best;
}

RegionTuningResult TuneRegion(const ClosedLoopModel& model, const CertificateOptions& search_options,
                              const ShapeSearchOptions& shapes, int grid, int refinements) {
  if (grid < 3 || refinements < 0) throw PreconditionError("TuneRegion: needs grid >= 3 and refinements >= 0");
  RegionTuningResult r;
  r.optimizer = fmt::format("log grid of {} psi in (0.02, 0.9) psi_max, then {} golden-section steps in log psi; "
                            "at each psi the shape search (S = I and {} SDP shapes)",
                            grid, refinements, shapes.decay_fractions.size());
  r.psi_max = -2.0 * model.A_C.eigenvalues().real().maxCoeff();
  if (!(r.psi_max > 0)) {
    r.message = fmt::format("no admissible psi: the closed loop's spectral abscissa is {:.6g} >= 0",
                            -r.psi_max / 2);
    return r;
  }
  auto ball = [&](double psi) {
    CertificateOptions o = search_options;
    o.psi = psi;
    const Certificate c = OptimizeCertificateShape(model, o, shapes);
    ++r.evaluations;
    const double radius = c.certified ? c.region_radius : 0.0;
    r.curve.emplace_back(psi, radius);
    return radius;
  };
  std::vector<double> psis, radii;
  for (int k = 0; k < grid; ++k) {
    psis.push_back(r.psi_max * 0.02 * std::pow(0.9 / 0.02, static_cast<double>(k) / (grid - 1)));
    radii.push_back(ball(psis.back()));
  }
  const auto best = static_cast<int>(std::max_element(radii.begin(), radii.end()) - radii.begin());
  r.psi_best = psis[static_cast<std::size_t>(best)];
  r.radius_best = radii[static_cast<std::size_t>(best)];
  r.interior_maximum = best > 0 && best < grid - 1;
  if (r.radius_best > 0 && r.interior_maximum) {
    // Golden section in log ψ on the bracket around the best grid point.
    double a = std::log(psis[static_cast<std::size_t>(best - 1)]), b = std::log(psis[static_cast<std::size_t>(best + 1)]);
    const double g = (std::sqrt(5.0) - 1) / 2;
    double x1 = b - g * (b - a), x2 = a + g * (b - a);
    double f1 = ball(std::exp(x1)), f2 = ball(std::exp(x2));
    for (int k = 2; k < refinements; ++k) {
      if (f1 >= f2) {
        b = x2, x2 = x1, f2 = f1, x1 = b - g * (b - a), f1 = ball(std::exp(x1));
      } else {
        a = x1, x1 = x2, f1 = f2, x2 = a + g * (b - a), f2 = ball(std::exp(x2));
      }
    }
    for (const auto& [psi, radius] : r.curve) {
      if (radius > r.radius_best) r.psi_best = psi, r.radius_best = radius;
    }
  }
  std::sort(r.curve.begin(), r.curve.end());
  r.ok = r.radius_best > 0;
  r.message = r.ok ? fmt::format("the largest certified ball, {:.6g}, at psi = {:.6g} ({:.3g} psi_max)", r.radius_best,
                                 r.psi_best, r.psi_best / r.psi_max)
                   : "no psi of the grid certified a region with any shape tried";
  return r;
}

}  // namespace stabilis::certify
