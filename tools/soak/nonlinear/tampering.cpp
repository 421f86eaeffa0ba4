#include "nonlinear/tampering.hpp"

#include <cmath>
#include <optional>
#include <sstream>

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
      return "spec.sha256 changed";
    case Tamper::kREntry:
      return "R entry (symmetric)";
    case Tamper::kCount:
      break;
  }
  return "?";
}

TamperCase MakeTamper(Tamper kind, const json& honest, const TamperContext& ctx, Random& random) {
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
  auto linear = [&](const MatrixXd& R, const LinearNumbers& numbers) {
    const std::string why = RefuteLinear(loop, R, numbers);
    if (!why.empty()) establish("(c) linear witness: " + why, why);
  };
  auto delta = [&](double c, double bound, const std::string& where) {
    if (auto w = FindDeltaAbove(loop, h.R, c, bound, random)) {
      establish("(d) delta witness", "a point of " + where + " has |delta| > the claimed bound " +
                                         Num(bound) + ": " + w->Describe());
      return true;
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

  switch (kind) {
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
      std::string hash = doc["spec"]["sha256"].get<std::string>();
      hash[0] = hash[0] == '0' ? '1' : '0';
      t.change = "spec.sha256: " + doc["spec"]["sha256"].get<std::string>().substr(0, 8) +
                 "... -> " + hash.substr(0, 8) + "...";
      doc["spec"]["sha256"] = hash;
      t.fields = {"spec.sha256"};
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
    case Tamper::kCount:
      break;
  }
  return t;
}

std::string RefuteHonest(const json& honest, const TamperContext& ctx, Random& random) {
  const Claimed h = Read(honest);
  const Loop& loop = *ctx.loop;
  if (auto w = FindDeltaAbove(loop, h.R, h.c, h.delta_bar, random))
    return "delta_bar on Omega_c: " + w->Describe();
  if (h.attracting_delta_bar) {
    if (auto w = FindDeltaAbove(loop, h.R, h.attracting_c, *h.attracting_delta_bar, random)) {
      return "attracting_delta_bar on Omega_attracting_c: " + w->Describe();
    }
  }
  if (auto w = FindLeaving(loop, h.R, h.c, random))
    return "Omega_c is not invariant: " + w->Describe();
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
