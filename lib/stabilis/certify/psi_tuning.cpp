#include "stabilis/certify/psi_tuning.hpp"

#include <nlopt.hpp>

#include <algorithm>
#include <cmath>
#include <functional>
#include <limits>
#include <sstream>

#include "stabilis/model/error.hpp"

namespace stabilis::certify {

namespace {

constexpr double kInfPsiScore = std::numeric_limits<double>::infinity();

// Objective in "smaller is better" form plus the certificate that produced it.
struct PsiEvaluation {
  double score = kInfPsiScore;  // log ε or −radius
  double value = kInfPsiScore;  // the reported objective (ε or radius)
  Certificate certificate;
};
using Evaluator = std::function<PsiEvaluation(double psi)>;

PsiTuningResult Tune(const Evaluator& evaluate, double psi_max, const PsiTuningOptions& options) {
  PsiTuningResult result;
  result.psi_max = psi_max;
  result.optimizer = "samples + NLopt LN_COBYLA";
  if (!(psi_max > 0.0) || !std::isfinite(psi_max)) {
    result.message = "no admissible psi: psi_max = " + std::to_string(psi_max) + " (A_C is not Hurwitz)";
    return result;
  }
  const int N = options.curve_points;
  const int budget = N + options.max_evaluations;
  const auto report = [&options, budget](int done) {
    if (options.progress) options.progress(std::min(done, budget), budget);
  };
  const double t0 = options.margin, t1 = 1.0 - options.margin;
  std::vector<PsiEvaluation> samples;
  int best = -1;
  for (int k = 0; k < N; ++k) {
    const double psi = psi_max * (t0 + (t1 - t0) * k / (N - 1));
    samples.push_back(evaluate(psi));
    report(++result.evaluations);
    result.eps_curve.emplace_back(psi, samples.back().value);
    if (std::isfinite(samples.back().score) && (best < 0 || samples.back().score < samples[best].score)) best = k;
  }
  if (best < 0) {
    result.message = "no psi on the sampled curve gives a certificate";
    report(budget);
    return result;
  }
  result.interior_minimum = best > 0 && best < N - 1 && std::isfinite(samples[best - 1].score) &&
                            std::isfinite(samples[best + 1].score);
  // Refine on the bracket [ψ_{best−1}, ψ_{best+1}].
  const double lo = result.eps_curve[std::max(best - 1, 0)].first;
  const double hi = result.eps_curve[std::min(best + 1, N - 1)].first;
  struct Context {
    const Evaluator* evaluate;
    PsiEvaluation best;
    double best_psi;
    int* evaluations;
    const std::function<void(int)>* report;
  } context{&evaluate, samples[best], result.eps_curve[best].first, &result.evaluations, nullptr};
  const std::function<void(int)> report_refinement = report;
  context.report = &report_refinement;
  auto objective = [](unsigned, const double* x, double*, void* data) -> double {
    auto* ctx = static_cast<Context*>(data);
    PsiEvaluation e = (*ctx->evaluate)(x[0]);
    (*ctx->report)(++*ctx->evaluations);
    if (e.score < ctx->best.score) {
      ctx->best_psi = x[0];
      ctx->best = std::move(e);
      return ctx->best.score;
    }
    return std::isfinite(e.score) ? e.score : 1e300;
  };
  std::string status = "ok";
  if (hi > lo) {
    nlopt::opt opt(nlopt::LN_COBYLA, 1);
    opt.set_lower_bounds(std::vector<double>{lo});
    opt.set_upper_bounds(std::vector<double>{hi});
    opt.set_min_objective(objective, &context);
    opt.set_xtol_rel(options.xtol_rel);
    opt.set_maxeval(options.max_evaluations);
    opt.set_initial_step(std::vector<double>{0.25 * (hi - lo)});
    std::vector<double> x{context.best_psi};
    double f = 0.0;
    try {
      opt.optimize(x, f);
    } catch (const std::exception& ex) {
      status = std::string("NLopt stopped: ") + ex.what();
    }
  }
  report(budget);
  result.ok = true;
  result.psi_best = context.best_psi;
  result.eps_best = context.best.value;
  result.best = context.best.certificate;
  std::ostringstream text;
  text << "psi = " << result.psi_best << " of psi_max = " << psi_max << " gives " << result.eps_best << "; "
       << (result.interior_minimum ? "interior optimum (the objective worsens towards both ends of (0, psi_max))"
                                   : "optimum at an end of the sampled range")
       << "; refinement: " << status;
  result.message = text.str();
  return result;
}

}  // namespace

std::string PsiObjectiveToString(PsiObjective objective) {
  return objective == PsiObjective::kMinimizeEps ? "min_eps" : "max_region";
}

bool StringToPsiObjective(const std::string& text, PsiObjective* objective) {
  if (text == "min_eps") *objective = PsiObjective::kMinimizeEps;
  else if (text == "max_region") *objective = PsiObjective::kMaximizeRegion;
  else return false;
  return true;
}

bool PsiTuningOptions::IsValid(std::string* error) const {
  std::ostringstream text;
  std::string inner;
  if (curve_points < 3) text << "curve_points = " << curve_points << ", expected >= 3";
  else if (!(margin > 0.0 && margin < 0.5)) text << "margin = " << margin << ", expected in (0, 0.5)";
  else if (!(xtol_rel > 0.0)) text << "xtol_rel = " << xtol_rel << ", expected > 0";
  else if (max_evaluations < 1) text << "max_evaluations = " << max_evaluations << ", expected >= 1";
  else if (!lyapunov.IsValid(&inner)) text << "lyapunov: " << inner;
  else return true;
  if (error) *error = "PsiTuningOptions: " + text.str();
  return false;
}

PsiTuningResult TunePsi(const Eigen::MatrixXd& A_C, const Eigen::MatrixXd& S, double delta_bar,
                        const PsiTuningOptions& options) {
  std::string error;
  if (!options.IsValid(&error)) throw PreconditionError("TunePsi: " + error);
  if (options.objective != PsiObjective::kMinimizeEps) {
    throw PreconditionError("TunePsi: the linear certificate supports objective min_eps only");
  }
  if (!(delta_bar > 0.0) || !std::isfinite(delta_bar)) {
    throw PreconditionError("TunePsi: delta_bar = " + std::to_string(delta_bar) + ", expected a finite value > 0");
  }
  if (A_C.rows() == 0 || A_C.rows() != A_C.cols() || S.rows() != A_C.rows() || S.cols() != A_C.rows()) {
    throw PreconditionError("TunePsi: A_C must be square and non-empty and S of the same size");
  }
  const double alpha = Eigen::EigenSolver<Eigen::MatrixXd>(A_C, false).eigenvalues().real().maxCoeff();
  const Evaluator evaluate = [&](double psi) {
    PsiEvaluation e;
    e.certificate = ComputeLinearCertificate(A_C, S, psi, delta_bar, options.lyapunov);
    if (e.certificate.certified && e.certificate.eps > 0.0 && std::isfinite(e.certificate.eps)) {
      e.value = e.certificate.eps;
      e.score = std::log(e.value);
    }
    return e;
  };
  return Tune(evaluate, -2.0 * alpha, options);
}

PsiTuningResult TunePsi(const ClosedLoopModel& model, const Eigen::MatrixXd& S,
                        const CertificateOptions& certificate_options, const PsiTuningOptions& options) {
  std::string error;
  if (!options.IsValid(&error)) throw PreconditionError("TunePsi: " + error);
  if (!certificate_options.IsValid(&error)) throw PreconditionError("TunePsi: " + error);
  model.Validate();
  const double alpha = Eigen::EigenSolver<Eigen::MatrixXd>(model.A_C, false).eigenvalues().real().maxCoeff();
  const bool region = options.objective == PsiObjective::kMaximizeRegion;
  const Evaluator evaluate = [&](double psi) {
    PsiEvaluation e;
    CertificateOptions o = certificate_options;
    o.psi = psi;
    o.common_lyapunov = CertificateOptions::CommonSearch::kOff;  // ε(ψ) with the spec's S: the curve is of one shape
    e.certificate = CertifyClosedLoop(model, S, o);
    e.value = region ? 0.0 : kInfPsiScore;
    if (!e.certificate.certified) return e;
    if (region) {
      e.value = e.certificate.region_radius;
      e.score = std::isfinite(e.value) ? -e.value : -1e300;
    } else if (e.certificate.eps_attracting > 0.0 && std::isfinite(e.certificate.eps_attracting)) {
      e.value = e.certificate.eps_attracting;
      e.score = std::log(e.value);
    } else if (e.certificate.eps_attracting == 0.0) {
      e.value = 0.0;
      e.score = -1e300;
    }
    return e;
  };
  return Tune(evaluate, -2.0 * alpha, options);
}

}  // namespace stabilis::certify
