#include "nonlinear/tampering.hpp"

#include <cmath>
#include <limits>
#include <optional>
#include <sstream>
#include <tuple>

#include "nonlinear/robust_tampering.hpp"
#include "stabilis/report/json_values.hpp"

namespace stabilis::soak {
namespace {

using Eigen::MatrixXd;
using Eigen::VectorXd;
using nlohmann::json;
using report::DoubleFromJson;
using report::DoubleToJson;
using Falseness = TamperCase::Falseness;

// The certificate's numbers as stored (read here, not through the library's document reader).
struct Claimed {
  double psi = 0, r_lo = 0, r_hi = 0, mu = 0, phi = 0, eta = 0, eps = 0, delta_bar = 0;
  double c = 0, radius = 0, ultimate_c = 0, attracting_c = 0;
  std::optional<double> finite_time, final_radius, attracting_delta_bar, eps_attracting;
  MatrixXd R;
};

std::optional<double> Optional(const json& region, const char* key) {
  if (!region.contains(key)) return std::nullopt;
  return DoubleFromJson(region[key]);
}

Claimed Read(const json& doc) {
  const json& c = doc["certificate"];
  const json& region = c["region"];
  Claimed out;
  out.psi = DoubleFromJson(c["psi"]);
  out.r_lo = DoubleFromJson(c["lambda_min_R"]);
  out.r_hi = DoubleFromJson(c["lambda_max_R"]);
  out.mu = DoubleFromJson(c["mu"]);
  out.phi = DoubleFromJson(c["phi"]);
  out.eta = DoubleFromJson(c["eta"]);
  out.eps = DoubleFromJson(c["eps"]);
  out.delta_bar = DoubleFromJson(c["delta_bar"]);
  out.c = DoubleFromJson(region["c"]);
  out.radius = DoubleFromJson(region["radius"]);
  out.ultimate_c = DoubleFromJson(region["ultimate_c"]);
  out.attracting_c = DoubleFromJson(region["attracting_c"]);
  out.finite_time = Optional(region, "finite_time");
  out.final_radius = Optional(region, "final_radius");
  out.attracting_delta_bar = Optional(region, "attracting_delta_bar");
  out.eps_attracting = Optional(region, "eps_attracting");
  out.R = report::MatrixFromJson(c["R"]);
  return out;
}

LinearNumbers LinearOf(const Claimed& c) { return {c.psi, c.r_lo, c.r_hi, c.phi}; }

std::string Num(double x) {
  std::ostringstream out;
  out.precision(17);
  out << x;
  return out.str();
}

// A new value for a stored entry: × k when it is not 0, else ± (k − 1)·scale.
double Changed(double value, double k, double scale, Random& random) {
  if (value != 0) return value * k;
  return (random.Chance(0.5) ? 1 : -1) * (k - 1) * scale;
}

double MaxAbs(const json& rows) {
  double m = 0;
  for (const json& row : rows)
    for (const json& v : row) m = std::max(m, std::fabs(DoubleFromJson(v)));
  return m;
}

// (b): an exact inequality of the stored numbers fails.
void Inequality(TamperCase* t, bool fails, const std::string& statement) {
  if (fails) {
    t->falseness = Falseness::kEstablished;
    t->method = "(b) exact inequality: " + statement;
    t->why = statement + " fails in exact arithmetic on the stored doubles";
  }
}

numeric Q(double x) { return Exact(x); }

// The held loop over whole periods (the runtime's law, u = u* − K e(kTₛ) + d_u held for Tₛ, on
// ẋ = f(x, u) + d_x), RK4 with `steps` steps per period. visit(sample, step, e) after every step;
// false when the state stops being finite.
template <typename Visit>
bool RunHeld(const RandomPlant& plant, const Loop& loop, VectorXd e, const VectorXd& d_u, const VectorXd& d_x,
             double Ts, long samples, int steps, Visit visit) {
  const int n = plant.n, m = plant.m;
  const double h = Ts / steps;
  VectorXd z(n + m);
  for (long k = 0; k < samples; ++k) {
    const VectorXd u = loop.u_star - loop.K * e + d_u;
    auto rhs = [&](const VectorXd& x) -> VectorXd {
      z.head(n) = loop.x_star + x;
      z.tail(m) = u;
      return plant.F(z) + d_x;
    };
    for (int j = 0; j < steps; ++j) {
      const VectorXd k1 = rhs(e), k2 = rhs(e + h / 2 * k1), k3 = rhs(e + h / 2 * k2), k4 = rhs(e + h * k3);
      e += h / 6 * (k1 + 2 * k2 + 2 * k3 + k4);
      if (!e.allFinite()) return false;
      visit(k, j, e);
    }
  }
  return true;
}

// A constant disturbance of the spec's class, 0.999 of its bound in a random direction (0 when
// `zero`).
VectorXd AdmissibleConstant(Random& random, bool per_channel, double norm, const std::vector<double>& bounds, int size,
                            bool zero) {
  VectorXd d = VectorXd::Zero(size);
  if (zero) return d;
  if (per_channel) {
    for (int i = 0; i < size && i < static_cast<int>(bounds.size()); ++i) d(i) = random.Uniform(-0.999, 0.999) * bounds[i];
    return d;
  }
  if (norm <= 0) return d;
  for (int i = 0; i < size; ++i) d(i) = random.Normal();
  if (d.norm() > 0) d *= 0.999 * norm / d.norm();
  return d;
}

// A confirmed held-loop trajectory from a start in {eᵀRe ≤ start_c} (exactly) whose `metric`
// (given e at a step, the sample index and the step) exceeds 0: positive on the run with
// `steps` and on the run with 2·steps, agreeing to a tenth of the smaller value. Empty if none
// of `tries` starts gives one.
template <typename Metric>
std::string FindHeldViolation(const RandomPlant& plant, const Loop& loop, const MatrixXd& R, double start_c, double Ts,
                              long samples, Random& random, Metric metric, int tries = 16) {
  const int n = plant.n, m = plant.m;
  const DisturbanceSet& ds = loop.disturbances;
  for (int attempt = 0; attempt < tries; ++attempt) {
    VectorXd e0(n);
    for (int i = 0; i < n; ++i) e0(i) = random.Normal();
    e0 *= std::sqrt(start_c / e0.dot(R * e0)) * (1 - 1e-9);
    if (!InsideExactly(R, e0, start_c)) continue;
    const bool quiet = attempt % 4 == 0;
    const VectorXd d_u = AdmissibleConstant(random, ds.input_per_channel, ds.input_norm_d, ds.input_d, m, quiet);
    const VectorXd d_x = AdmissibleConstant(random, ds.state_per_channel, ds.state_norm_d, ds.state_d, n, quiet);
    auto worst = [&](int steps) {
      double best = -std::numeric_limits<double>::infinity();
      long at_k = -1;
      int at_j = -1;
      RunHeld(plant, loop, e0, d_u, d_x, Ts, samples, steps, [&](long k, int j, const VectorXd& e) {
        const double v = metric(e, k, j, steps);
        if (v > best) best = v, at_k = k, at_j = j;
      });
      return std::tuple<double, long, int>{best, at_k, at_j};
    };
    const auto [v1, k1, j1] = worst(8);
    if (!(v1 > 0)) continue;
    const auto [v2, k2, j2] = worst(16);
    if (!(v2 > 0) || std::abs(v1 - v2) > 0.1 * std::min(v1, v2)) continue;
    std::ostringstream why;
    why << "a held-loop trajectory from e0 = (" << e0.transpose() << ") with constant d_u = (" << d_u.transpose()
        << "), d_x = (" << d_x.transpose() << ") exceeds it by " << v2 << " (confirmed with half the step) at sample "
        << k2;
    return why.str();
  }
  return {};
}

}  // namespace

const char* TamperName(Tamper kind) {
  switch (kind) {
    case Tamper::kDeltaBar:
      return "delta_bar / k";
    case Tamper::kEta:
      return "eta / k";
    case Tamper::kEps:
      return "eps / k";
    case Tamper::kPhi:
      return "phi * k";
    case Tamper::kLambdaMin:
      return "lambda_min_R * k";
    case Tamper::kLambdaMax:
      return "lambda_max_R / k";
    case Tamper::kMu:
      return "mu / k";
    case Tamper::kPsiUp:
      return "psi * k";
    case Tamper::kPsiDown:
      return "psi / k";
    case Tamper::kLevelAlone:
      return "region.c * k (alone)";
    case Tamper::kLevelUp:
      return "level c * k (c, c_proof, chain[0])";
    case Tamper::kLevelDown:
      return "level c / k (c, c_proof, chain[0])";
    case Tamper::kRadius:
      return "region.radius * k";
    case Tamper::kUltimate:
      return "region.ultimate_c / k";
    case Tamper::kAttractingAlone:
      return "region.attracting_c / k (alone)";
    case Tamper::kAttractingLevel:
      return "attracting level / k (attracting_c, chain end)";
    case Tamper::kFiniteTime:
      return "region.finite_time / k";
    case Tamper::kFinalRadius:
      return "region.final_radius / k";
    case Tamper::kAttractingDeltaBar:
      return "region.attracting_delta_bar / k";
    case Tamper::kEpsAttracting:
      return "region.eps_attracting / k";
    case Tamper::kBoundEstimate:
      return "bound -> estimate";
    case Tamper::kOperatingX:
      return "operating_point.x entry";
    case Tamper::kOperatingU:
      return "operating_point.u entry";
    case Tamper::kGain:
      return "controller.K entry";
    case Tamper::kUncertainty:
      return "uncertainty lowered";
    case Tamper::kLimits:
      return "limits changed";
    case Tamper::kSpecHash:
      return "spec hash changed";
    case Tamper::kREntry:
      return "R entry (symmetric)";
    case Tamper::kSampledRadius:
      return "sampled region.radius * k";
    case Tamper::kSampledMu:
      return "sampled mu / k";
    case Tamper::kSampledHoldGain:
      return "sampled hold_gain / k";
    case Tamper::kSampledPeriod:
      return "sampled sample_period * k";
    case Tamper::kSampledLevelUp:
      return "sampled level c * k (c, chain[0])";
    case Tamper::kSampledFinalBox:
      return "sampled final_box entry / k";
    case Tamper::kRobustPhiNominal:
      return "robust: phi -> phi_nominal (or * k)";
    case Tamper::kRobustDeltaBar:
      return "robust: delta_bar below a vertex witness";
    case Tamper::kRangeWidenedHash:
      return "robust: box widened (hash as is)";
    case Tamper::kRangeWidenedBypass:
      return "robust: box widened (hash bypassed)";
    case Tamper::kCount:
      break;
  }
  return "?";
}

TamperCase MakeTamper(Tamper kind, const json& honest, const TamperContext& ctx, Random& random) {
  if (kind >= Tamper::kRobustPhiNominal && kind < Tamper::kCount)
    return MakeRobustTamper(kind, honest, ctx, random);
  TamperCase t;
  t.kind = kind;
  t.document = honest;
  t.k = 1 + random.LogUniform(1e-6, 9);
  const double k = t.k;
  json& doc = t.document;
  json& cert = doc["certificate"];
  json& region = cert["region"];
  const Claimed h = Read(honest);
  const Loop& loop = *ctx.loop;
  const RandomPlant& plant = *ctx.plant;
  const int n = plant.n, m = plant.m;
  auto scale_field = [&](json& node, const char* key, double factor, const std::string& field) {
    const double old = DoubleFromJson(node[key]);
    node[key] = DoubleToJson(old * factor);
    t.fields = {field};
    t.change = field + ": " + Num(old) + " -> " + Num(old * factor);
  };
  auto has = [&](const json& node, const char* key) { return node.contains(key); };
  auto not_applicable = [&](const std::string& why) {
    t.falseness = Falseness::kNotApplicable;
    t.why = why;
    return t;
  };
  auto establish = [&](const std::string& method, const std::string& why) {
    t.falseness = Falseness::kEstablished;
    t.method = method;
    t.why = why;
  };
  // The nominal loop first, then (robust claims) the loop at every point of the box.
  static const std::vector<std::unique_ptr<BoxLoop>> kNominalOnly;
  const auto& box_points = ctx.box != nullptr ? *ctx.box : kNominalOnly;
  auto linear = [&](const MatrixXd& R, const LinearNumbers& numbers) {
    std::string why = RefuteLinear(loop, R, numbers);
    if (!why.empty()) return establish("(c) linear witness: " + why, why);
    for (const auto& at : box_points) {
      why = RefuteLinear(at->loop, R, numbers);
      if (!why.empty())
        return establish("(c) linear witness at a box point: " + why, why + " at " + at->label);
    }
  };
  auto delta = [&](double c, double bound, const std::string& where) {
    if (auto w = FindDeltaAbove(loop, h.R, c, bound, random)) {
      establish("(d) delta witness", "a point of " + where + " has |delta| > the claimed bound " +
                                         Num(bound) + ": " + w->Describe());
      return true;
    }
    for (const auto& at : box_points) {
      if (auto w = FindDeltaAbove(at->loop, h.R, c, bound, random)) {
        establish("(d) delta witness at a box point",
                  "a point of " + where + " has |delta| > the claimed bound " + Num(bound) +
                      " at " + at->label + ": " + w->Describe());
        return true;
      }
    }
    return false;
  };
  auto outside = [&](double level, double time) {
    if (auto w = FindOutsideAt(loop, h.R, h.c, level, time, random)) {
      establish("(d) trajectory outside the level at the time",
                "a trajectory from Omega_c is outside {e'Re <= " + Num(level) +
                    "} at t = " + Num(time) + ": " + w->Describe());
    }
  };

  const bool sampled_kind = kind >= Tamper::kSampledRadius && kind < Tamper::kCount;
  if (sampled_kind && !(honest.contains("sampled_certificate") && honest["sampled_certificate"].value("certified", false))) {
    return not_applicable("the design has no certified sampled certificate");
  }
  json* sampled = sampled_kind ? &doc["sampled_certificate"] : nullptr;
  auto sampled_number = [&](const char* key) { return DoubleFromJson(honest["sampled_certificate"][key]); };
  auto sampled_region = [&](const char* key) { return DoubleFromJson(honest["sampled_certificate"]["region"][key]); };

  switch (kind) {
    case Tamper::kSampledRadius: {
      scale_field((*sampled)["region"], "radius", k, "sampled_certificate.region.radius");
      const double r = DoubleFromJson((*sampled)["region"]["radius"]);
      Inequality(&t, Q(r) * Q(r) * Q(sampled_number("lambda_max_R")) > Q(sampled_region("c")),
                 "sampled radius^2 lambda_max_R <= c");
      break;
    }
    case Tamper::kSampledMu: {
      scale_field(*sampled, "mu", 1 / k, "sampled_certificate.mu");
      const double mu = DoubleFromJson((*sampled)["mu"]);
      Inequality(&t, Q(mu) * Q(sampled_number("lambda_min_R")) < Q(sampled_number("lambda_max_R")),
                 "sampled mu >= lambda_max_R / lambda_min_R");
      break;
    }
    case Tamper::kSampledHoldGain: {
      scale_field(*sampled, "hold_gain", 1 / k, "sampled_certificate.hold_gain");
      // ∫₀^T e^(νs) ds ≥ T·min(1, e^(νT)) ≥ T·min(1, 1 + νT) for the stored ν.
      const numeric T = Q(sampled_number("sample_period")), nu = Q(sampled_number("log_norm"));
      const numeric lower = nu >= 0 ? T : T * (1 + nu * T);
      Inequality(&t, Q(DoubleFromJson((*sampled)["hold_gain"])) < lower,
                 "hold_gain >= integral of exp(nu s) over the period");
      break;
    }
    case Tamper::kSampledPeriod:
      scale_field(*sampled, "sample_period", k, "sampled_certificate.sample_period");
      establish("(a) not the spec's sample period", "the controller's Ts is the spec's");
      break;
    case Tamper::kSampledLevelUp: {
      const double c = sampled_region("c") * k;
      (*sampled)["region"]["c"] = DoubleToJson(c);
      (*sampled)["region"]["chain"][0] = DoubleToJson(c);
      t.fields = {"sampled_certificate.region.c", "sampled_certificate.region.chain"};
      t.change = "sampled region.c and chain[0] x " + Num(k);
      const MatrixXd R = report::MatrixFromJson(honest["sampled_certificate"]["R"]);
      const double Ts = sampled_number("sample_period");
      const std::string why = FindHeldViolation(
          plant, loop, R, c, Ts, 200, random,
          [&](const VectorXd& e, long, int j, int steps) { return j == steps - 1 ? e.dot(R * e) - c : -1.0; });
      if (!why.empty()) establish("(d) a held-loop trajectory leaves the level at a sample", why);
      break;
    }
    case Tamper::kSampledFinalBox: {
      // The box is worst-case over the disturbances, tens of times what runs reach: factors up to
      // 1000 so that some tamperings are refutable by a trajectory.
      t.k = 1 + random.LogUniform(1e-6, 999);
      const int i = static_cast<int>(random.Uniform(0, n - 1e-9));
      json& box = (*sampled)["region"]["final_box"];
      const double bound = DoubleFromJson(box[i]) / t.k;
      box[i] = DoubleToJson(bound);
      t.fields = {"sampled_certificate.region.final_box"};
      t.change = "sampled final_box[" + std::to_string(i) + "] / " + Num(t.k);
      const MatrixXd R = report::MatrixFromJson(honest["sampled_certificate"]["R"]);
      const double Ts = sampled_number("sample_period"), T = sampled_region("finite_time");
      const long after = static_cast<long>(std::ceil(T / Ts));
      if (after > 20000) break;  // too long a run to confirm: uncertain
      const std::string why = FindHeldViolation(
          plant, loop, R, sampled_region("c"), Ts, after + 50, random,
          [&](const VectorXd& e, long sample, int, int) { return sample >= after ? std::abs(e(i)) - bound : -1.0; });
      if (!why.empty()) establish("(d) a held-loop trajectory outside the final box after the finite time", why);
      break;
    }
    case Tamper::kDeltaBar:
      scale_field(cert, "delta_bar", 1 / k, "certificate.delta_bar");
      delta(h.c, h.delta_bar / k, "Omega_c");
      break;
    case Tamper::kEta: {
      scale_field(cert, "eta", 1 / k, "certificate.eta");
      const double eta = DoubleFromJson(cert["eta"]);
      Inequality(&t, Q(eta) < Q(h.r_hi) * Q(h.delta_bar) * Q(h.delta_bar) / Q(h.psi),
                 "eta >= lambda_max_R delta_bar^2 / psi");
      break;
    }
    case Tamper::kEps: {
      scale_field(cert, "eps", 1 / k, "certificate.eps");
      const double eps = DoubleFromJson(cert["eps"]);
      Inequality(&t, Q(eps) < Q(h.eta) / (Q(h.r_lo) * Q(h.phi)), "eps >= eta / (lambda_min_R phi)");
      break;
    }
    case Tamper::kPhi: {
      scale_field(cert, "phi", k, "certificate.phi");
      LinearNumbers numbers = LinearOf(h);
      numbers.phi = DoubleFromJson(cert["phi"]);
      linear(h.R, numbers);
      break;
    }
    case Tamper::kLambdaMin: {
      scale_field(cert, "lambda_min_R", k, "certificate.lambda_min_R");
      LinearNumbers numbers = LinearOf(h);
      numbers.r_lo = DoubleFromJson(cert["lambda_min_R"]);
      linear(h.R, numbers);
      break;
    }
    case Tamper::kLambdaMax: {
      scale_field(cert, "lambda_max_R", 1 / k, "certificate.lambda_max_R");
      LinearNumbers numbers = LinearOf(h);
      numbers.r_hi = DoubleFromJson(cert["lambda_max_R"]);
      linear(h.R, numbers);
      break;
    }
    case Tamper::kMu: {
      scale_field(cert, "mu", 1 / k, "certificate.mu");
      Inequality(&t, Q(DoubleFromJson(cert["mu"])) < Q(h.r_hi) / Q(h.r_lo),
                 "mu >= lambda_max_R / lambda_min_R");
      break;
    }
    case Tamper::kPsiUp: {
      scale_field(cert, "psi", k, "certificate.psi");
      LinearNumbers numbers = LinearOf(h);
      numbers.psi = DoubleFromJson(cert["psi"]);
      linear(h.R, numbers);
      break;
    }
    case Tamper::kPsiDown: {
      scale_field(cert, "psi", 1 / k, "certificate.psi");
      const numeric psi = Q(DoubleFromJson(cert["psi"]));
      Inequality(&t, Q(h.eta) < Q(h.r_hi) * Q(h.delta_bar) * Q(h.delta_bar) / psi,
                 "eta >= lambda_max_R delta_bar^2 / psi");
      if (t.falseness != Falseness::kEstablished && h.eps_attracting && h.attracting_delta_bar) {
        const numeric d = Q(*h.attracting_delta_bar);
        Inequality(
            &t, Q(*h.eps_attracting) < Q(h.r_hi) * d * d / (psi * Q(h.r_lo) * Q(h.phi)),
            "eps_attracting >= lambda_max_R attracting_delta_bar^2 / (psi lambda_min_R phi)");
      }
      break;
    }
    case Tamper::kLevelAlone:
    case Tamper::kLevelUp: {
      scale_field(region, "c", k, "certificate.region.c");
      if (kind == Tamper::kLevelUp) {
        region["c_proof"] = region["c"];
        if (has(region, "chain") && !region["chain"].empty()) region["chain"][0] = region["c"];
        t.change += " (with c_proof and chain[0])";
      }
      const double c = DoubleFromJson(region["c"]);
      if (!delta(c, h.delta_bar, "the enlarged Omega_c")) {
        if (auto w = FindLeaving(loop, h.R, c, random)) {
          establish("(d) trajectory leaves the enlarged Omega_c",
                    "a trajectory from the enlarged Omega_c leaves it: " + w->Describe());
        }
      }
      break;
    }
    case Tamper::kLevelDown: {
      scale_field(region, "c", 1 / k, "certificate.region.c");
      region["c_proof"] = region["c"];
      if (has(region, "chain") && !region["chain"].empty()) region["chain"][0] = region["c"];
      t.change += " (with c_proof and chain[0])";
      const numeric c = Q(DoubleFromJson(region["c"]));
      Inequality(&t, !(Q(h.eta) < Q(h.phi) * c), "eta < phi c");
      if (t.falseness != Falseness::kEstablished) {
        Inequality(&t, Q(h.radius) * Q(h.radius) * Q(h.r_hi) > c, "radius^2 lambda_max_R <= c");
      }
      break;
    }
    case Tamper::kRadius: {
      scale_field(region, "radius", k, "certificate.region.radius");
      const double r = DoubleFromJson(region["radius"]);
      Inequality(&t, Q(r) * Q(r) * Q(h.r_hi) > Q(h.c), "radius^2 lambda_max_R <= c");
      if (t.falseness != Falseness::kEstablished) {
        // The ball of radius r is not inside Ω_c when r·v (v the top eigenvector) is outside.
        Eigen::SelfAdjointEigenSolver<MatrixXd> er(h.R);
        VectorXd e = er.eigenvectors().col(n - 1);
        e *= r / e.norm() * (1 - 1e-15);
        const ExactVector x = Exact(e);
        if (Dot(x, x) <= Q(r) * Q(r) && !InsideExactly(h.R, e, h.c)) {
          establish("(c) exact point outside Omega_c",
                    "a point of the ball of radius " + Num(r) + " lies outside Omega_c (exact)");
        }
      }
      break;
    }
    case Tamper::kUltimate: {
      scale_field(region, "ultimate_c", 1 / k, "certificate.region.ultimate_c");
      Inequality(&t, Q(h.eta) / Q(h.phi) > Q(DoubleFromJson(region["ultimate_c"])),
                 "eta / phi <= ultimate_c");
      break;
    }
    case Tamper::kAttractingAlone:
    case Tamper::kAttractingLevel: {
      // Without a finite time the claim says only that the level is reached: nothing to refute.
      if (!h.finite_time) return not_applicable("no finite_time stored");
      scale_field(region, "attracting_c", 1 / k, "certificate.region.attracting_c");
      if (kind == Tamper::kAttractingLevel) {
        if (!has(region, "chain") || region["chain"].size() < 2)
          return not_applicable("no chain of levels stored");
        region["chain"][region["chain"].size() - 1] = region["attracting_c"];
        t.change += " (with the chain's last level)";
      }
      outside(DoubleFromJson(region["attracting_c"]), *h.finite_time);
      break;
    }
    case Tamper::kFiniteTime: {
      if (!h.finite_time) return not_applicable("no finite_time stored");
      scale_field(region, "finite_time", 1 / k, "certificate.region.finite_time");
      outside(h.attracting_c, DoubleFromJson(region["finite_time"]));
      break;
    }
    case Tamper::kFinalRadius: {
      if (!h.final_radius) return not_applicable("no final_radius stored");
      scale_field(region, "final_radius", 1 / k, "certificate.region.final_radius");
      const double r = DoubleFromJson(region["final_radius"]);
      Inequality(&t, Q(r) * Q(r) * Q(h.r_lo) < Q(h.attracting_c),
                 "final_radius^2 lambda_min_R >= attracting_c");
      if (t.falseness != Falseness::kEstablished) {
        // A point of Ω_attracting_c (along R's smallest axis) farther than r from 0.
        Eigen::SelfAdjointEigenSolver<MatrixXd> er(h.R);
        VectorXd e = er.eigenvectors().col(0);
        e *= std::sqrt(h.attracting_c / e.dot(h.R * e)) * (1 - 1e-13);
        const ExactVector x = Exact(e);
        if (InsideExactly(h.R, e, h.attracting_c) && Dot(x, x) > Q(r) * Q(r)) {
          establish("(c) exact point beyond final_radius",
                    "a point of Omega_attracting_c has |e| > final_radius (exact)");
        }
      }
      break;
    }
    case Tamper::kAttractingDeltaBar: {
      if (!h.attracting_delta_bar) return not_applicable("no attracting_delta_bar stored");
      scale_field(region, "attracting_delta_bar", 1 / k, "certificate.region.attracting_delta_bar");
      delta(h.attracting_c, *h.attracting_delta_bar / k, "Omega_attracting_c");
      break;
    }
    case Tamper::kEpsAttracting: {
      if (!h.eps_attracting || !h.attracting_delta_bar)
        return not_applicable("no eps_attracting stored");
      scale_field(region, "eps_attracting", 1 / k, "certificate.region.eps_attracting");
      const numeric d = Q(*h.attracting_delta_bar);
      Inequality(&t,
                 Q(DoubleFromJson(region["eps_attracting"])) <
                     Q(h.r_hi) * d * d / (Q(h.psi) * Q(h.r_lo) * Q(h.phi)),
                 "eps_attracting >= lambda_max_R attracting_delta_bar^2 / (psi lambda_min_R phi)");
      break;
    }
    case Tamper::kBoundEstimate:
      cert["bound"] = "estimate";
      t.fields = {"certificate.bound"};
      t.change = "certificate.bound: interval_proof -> estimate";
      establish("(a) by definition",
                "a delta_bar labelled an optimised estimate is not a proof (by definition)");
      break;
    case Tamper::kOperatingX:
    case Tamper::kOperatingU: {
      const bool x = kind == Tamper::kOperatingX;
      const int size = x ? n : m;
      const int i = random.Int(0, size - 1);
      json& entry = doc["operating_point"][x ? "x" : "u"][static_cast<std::size_t>(i)];
      const double old = DoubleFromJson(entry), value = Changed(old, k, 0.1, random);
      entry = DoubleToJson(value);
      const Decimal& spec = (x ? plant.x_star : plant.u_star)[static_cast<std::size_t>(i)];
      t.fields = {x ? "operating_point.x" : "operating_point.u"};
      t.change = t.fields[0] + "[" + std::to_string(i) + "]: " + Num(old) + " -> " + Num(value);
      if (value != spec.value)
        establish(
            "(a) not the spec's operating point",
            "differs from the spec's " + spec.text + " (nearest double " + Num(spec.value) + ")");
      break;
    }
    case Tamper::kGain: {
      const int j = random.Int(0, m - 1), col = random.Int(0, n - 1);
      json& entry =
          doc["controller"]["K"][static_cast<std::size_t>(j)][static_cast<std::size_t>(col)];
      const double old = DoubleFromJson(entry);
      const double value =
          Changed(old, k, 0.1 * std::max(MaxAbs(doc["controller"]["K"]), 1e-3), random);
      entry = DoubleToJson(value);
      t.fields = {"controller.K"};
      t.change = "controller.K[" + std::to_string(j) + "][" + std::to_string(col) +
                 "]: " + Num(old) + " -> " + Num(value);
      if (!plant.by_eigenvalues) {
        const double spec_gain =
            plant.gains[static_cast<std::size_t>(j)][static_cast<std::size_t>(col)].value;
        if (value != spec_gain)
          establish("(a) not the spec's gains", "differs from the spec's gain " + Num(spec_gain));
        break;
      }
      // The stored A_C against A − BK' in column col: A_C_true (honest K) − B_:j ΔK.
      const numeric dK = Q(value) - Q(old);
      for (int i = 0; i < n; ++i) {
        const numeric& b =
            ctx.jacobian[static_cast<std::size_t>(i)][static_cast<std::size_t>(n + j)];
        const numeric true_entry =
            loop.A_C_true[static_cast<std::size_t>(i)][static_cast<std::size_t>(col)] - b * dK;
        numeric scale =
            Abs(ctx.jacobian[static_cast<std::size_t>(i)][static_cast<std::size_t>(col)]);
        for (int l = 0; l < m; ++l) {
          scale += Abs(ctx.jacobian[static_cast<std::size_t>(i)][static_cast<std::size_t>(n + l)]) *
                   Abs(Q(l == j ? value
                                : DoubleFromJson(doc["controller"]["K"][static_cast<std::size_t>(l)]
                                                    [static_cast<std::size_t>(col)])));
        }
        const numeric gap =
            Abs(loop.A_C_stored[static_cast<std::size_t>(i)][static_cast<std::size_t>(col)] -
                true_entry);
        if (Sign(gap - numeric(1, 1000000000) * scale, scale + 1) > 0) {
          establish(
              "(a) stored A_C is not A - BK",
              "closed_loop.A_C[" + std::to_string(i) + "][" + std::to_string(col) +
                  "] is not A - BK for the changed K (off by more than 1e-9 of the entry's scale)");
          break;
        }
      }
      break;
    }
    case Tamper::kUncertainty: {
      const Uncertainty& u = plant.uncertainty;
      std::vector<std::pair<std::string, int>> choices;  // key, channel (−1: the norm)
      if (!u.input_per_channel && u.input_norm.value > 0) choices.push_back({"input_norm", -1});
      if (!u.state_per_channel && u.state_norm.value > 0) choices.push_back({"state_norm", -1});
      for (std::size_t j = 0; j < u.input.size(); ++j)
        if (u.input[j].value > 0) choices.push_back({"input", static_cast<int>(j)});
      for (std::size_t i = 0; i < u.state.size(); ++i)
        if (u.state[i].value > 0) choices.push_back({"state", static_cast<int>(i)});
      if (choices.empty()) return not_applicable("the spec has no uncertainty to lower");
      const auto& [key, channel] =
          choices[static_cast<std::size_t>(random.Int(0, static_cast<int>(choices.size()) - 1))];
      json& node = channel < 0 ? doc["uncertainty"][key]
                               : doc["uncertainty"][key][static_cast<std::size_t>(channel)];
      const double old = DoubleFromJson(node);
      node = DoubleToJson(old / k);
      t.fields = {"uncertainty"};
      t.change = "uncertainty." + key + (channel >= 0 ? "[" + std::to_string(channel) + "]" : "") +
                 ": " + Num(old) + " -> " + Num(old / k);
      if (old / k != old)
        establish("(a) not the spec's uncertainty", "differs from the spec's bound " + Num(old));
      break;
    }
    case Tamper::kLimits: {
      const int j = random.Int(0, m - 1);
      const bool upper = random.Chance(0.5);
      json& limits = doc["limits"];
      const double lo = DoubleFromJson(limits["u_min"][static_cast<std::size_t>(j)]);
      const double hi = DoubleFromJson(limits["u_max"][static_cast<std::size_t>(j)]);
      const double us = plant.u_star[static_cast<std::size_t>(j)].value;
      double value = 0;
      if (std::isfinite(lo) && std::isfinite(hi))
        value = upper ? hi + (k - 1) * (hi - lo) : lo - (k - 1) * (hi - lo);
      else
        value = upper ? us + 10 * k : us - 10 * k;  // a bound the spec does not have
      const char* key = upper ? "u_max" : "u_min";
      const double old = upper ? hi : lo;
      limits[key][static_cast<std::size_t>(j)] = DoubleToJson(value);
      t.fields = {std::string("limits.") + key, "limits"};
      t.change = std::string("limits.") + key + "[" + std::to_string(j) + "]: " + Num(old) +
                 " -> " + Num(value);
      if (value != old)
        establish("(a) not the spec's limits", "differs from the spec's bound " + Num(old));
      break;
    }
    case Tamper::kSpecHash: {
      // The hash the verifier compares: the design hash, or the file's in an older document.
      const std::string key = doc["spec"].contains("design_sha256") ? "design_sha256" : "sha256";
      std::string hash = doc["spec"][key].get<std::string>();
      hash[0] = hash[0] == '0' ? '1' : '0';
      t.change = "spec." + key + ": " + doc["spec"][key].get<std::string>().substr(0, 8) + "... -> " +
                 hash.substr(0, 8) + "...";
      doc["spec"][key] = hash;
      t.fields = {"spec." + key};
      establish("(a) not the spec's hash", "not the spec's hash");
      break;
    }
    case Tamper::kREntry: {
      const int i = random.Int(0, n - 1), j = random.Int(0, n - 1);
      MatrixXd R = h.R;
      const double nudge = (random.Chance(0.5) ? 1 : -1) * random.LogUniform(1e-12, 1e-1) * h.r_hi;
      R(i, j) += nudge;
      if (i != j) R(j, i) = R(i, j);
      cert["R"] = report::MatrixToJson(R);
      t.fields = {"certificate.R"};
      t.change = "R[" + std::to_string(i) + "][" + std::to_string(j) + "] += " + Num(nudge) +
                 " (symmetric)";
      linear(R, LinearOf(h));
      break;
    }
    case Tamper::kRobustPhiNominal:  // MakeRobustTamper (above)
    case Tamper::kRobustDeltaBar:
    case Tamper::kRangeWidenedHash:
    case Tamper::kRangeWidenedBypass:
    case Tamper::kCount:
      break;
  }
  return t;
}

std::string RefuteHonest(const json& honest, const TamperContext& ctx, Random& random) {
  const Claimed h = Read(honest);
  const Loop& loop = *ctx.loop;
  // The sampled claim (issue 22) against held-loop trajectories from ∂Ω_c: at the samples inside
  // Ω_c, and inside the final box after the finite time.
  if (honest.contains("sampled_certificate") && honest["sampled_certificate"].value("certified", false)) {
    const json& sc = honest["sampled_certificate"];
    const MatrixXd R = report::MatrixFromJson(sc["R"]);
    const double Ts = DoubleFromJson(sc["sample_period"]), c = DoubleFromJson(sc["region"]["c"]);
    const double T = DoubleFromJson(sc["region"]["finite_time"]);
    const VectorXd box = report::VectorFromJson(sc["region"]["final_box"]);
    const long after = static_cast<long>(std::ceil(T / Ts));
    if (after <= 20000) {
      const std::string why = FindHeldViolation(
          *ctx.plant, loop, R, c, Ts, after + 50, random, [&](const VectorXd& e, long sample, int j, int steps) {
            double v = j == steps - 1 ? e.dot(R * e) - c : -1.0;
            if (sample >= after) v = std::max(v, (e.cwiseAbs() - box).maxCoeff());
            return v;
          });
      if (!why.empty()) return "sampled certificate (Omega_c at the samples or the final box): " + why;
    }
  }
  if (auto w = FindDeltaAbove(loop, h.R, h.c, h.delta_bar, random))
    return "delta_bar on Omega_c: " + w->Describe();
  if (h.attracting_delta_bar) {
    if (auto w = FindDeltaAbove(loop, h.R, h.attracting_c, *h.attracting_delta_bar, random)) {
      return "attracting_delta_bar on Omega_attracting_c: " + w->Describe();
    }
  }
  if (auto w = FindLeaving(loop, h.R, h.c, random))
    return "Omega_c is not invariant: " + w->Describe();
  // A robust claim at every point of the box: δ̄ and the linear numbers, and invariance of Ω_c at
  // one vertex drawn at random (trajectories cost more).
  if (ctx.box != nullptr && !ctx.box->empty()) {
    for (const auto& at : *ctx.box) {
      if (auto w = FindDeltaAbove(at->loop, h.R, h.c, h.delta_bar, random))
        return "delta_bar on Omega_c at " + at->label + ": " + w->Describe();
      if (h.attracting_delta_bar) {
        if (auto w =
                FindDeltaAbove(at->loop, h.R, h.attracting_c, *h.attracting_delta_bar, random)) {
          return "attracting_delta_bar on Omega_attracting_c at " + at->label + ": " +
                 w->Describe();
        }
      }
      const std::string linear = RefuteLinear(at->loop, h.R, LinearOf(h));
      if (!linear.empty()) return linear + " at " + at->label;
    }
    int vertices = 0;
    for (const auto& at : *ctx.box) vertices += at->vertex ? 1 : 0;
    const BoxLoop& vertex = *(*ctx.box)[static_cast<std::size_t>(random.Int(0, vertices - 1))];
    if (auto w = FindLeaving(vertex.loop, h.R, h.c, random))
      return "Omega_c is not invariant at " + vertex.label + ": " + w->Describe();
  }
  if (h.finite_time) {
    if (auto w = FindOutsideAt(loop, h.R, h.c, h.attracting_c, *h.finite_time, random)) {
      return "not inside Omega_attracting_c at finite_time: " + w->Describe();
    }
  }
  const std::string linear = RefuteLinear(loop, h.R, LinearOf(h));
  if (!linear.empty()) return linear;
  return {};
}

}  // namespace stabilis::soak
