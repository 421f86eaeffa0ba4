#include "nonlinear/robust_tampering.hpp"

#include <cmath>
#include <optional>
#include <sstream>

#include "stabilis/model/error.hpp"
#include "stabilis/report/json_values.hpp"

namespace stabilis::soak {
namespace {

using Eigen::MatrixXd;
using nlohmann::json;
using report::DoubleFromJson;
using report::DoubleToJson;
using Falseness = TamperCase::Falseness;

std::string Num(double x) {
  std::ostringstream out;
  out.precision(17);
  out << x;
  return out.str();
}

// The certificate numbers the robust witnesses test (as stored).
struct Stored {
  LinearNumbers linear;
  double delta_bar = 0, c = 0;
  std::optional<double> attracting_c, attracting_delta_bar;
  MatrixXd R;
};

Stored Read(const json& doc) {
  const json& c = doc["certificate"];
  Stored s;
  s.linear = {DoubleFromJson(c["psi"]), DoubleFromJson(c["lambda_min_R"]),
              DoubleFromJson(c["lambda_max_R"]), DoubleFromJson(c["phi"])};
  s.delta_bar = DoubleFromJson(c["delta_bar"]);
  s.c = DoubleFromJson(c["region"]["c"]);
  if (c["region"].contains("attracting_delta_bar")) {
    s.attracting_c = DoubleFromJson(c["region"]["attracting_c"]);
    s.attracting_delta_bar = DoubleFromJson(c["region"]["attracting_delta_bar"]);
  }
  s.R = report::MatrixFromJson(c["R"]);
  return s;
}

// The widened box: the plant's intervals with one changed or one added (robust_tampering.hpp).
struct Widened {
  std::vector<ParameterInterval> ranges;
  std::string change;
};

std::optional<Widened> Widen(const RandomPlant& plant, Random& random) {
  const std::vector<std::string> names = plant.ParameterNames();
  if (names.empty()) return std::nullopt;
  Widened w{plant.ranges, {}};
  std::vector<std::string> free;
  for (const std::string& name : names) {
    bool ranged = false;
    for (const ParameterInterval& r : plant.ranges) ranged = ranged || r.parameter == name;
    if (!ranged) free.push_back(name);
  }
  const double a = random.LogUniform(0.05, 3);  // the width added, relative to the old width
  if (!w.ranges.empty() && (free.empty() || random.Chance(0.7))) {
    ParameterInterval& r =
        w.ranges[static_cast<std::size_t>(random.Int(0, static_cast<int>(w.ranges.size()) - 1))];
    const std::string before = r.Yaml();
    const double lo = r.Lower(), hi = r.Upper(), width = hi - lo;
    if (r.tolerance) {
      r.percent = MakeDecimal(r.percent.value * (1 + a), 3);
      if (!(r.percent.value < 99)) r.percent = MakeDecimal(99, 2);
    } else {
      const int end = random.Int(0, 2);  // 0 both, 1 the lower only, 2 the upper only
      if (end != 2) r.lower = MakeDecimal(lo - a * width, 6);
      if (end != 1) r.upper = MakeDecimal(hi + a * width, 6);
    }
    w.change = r.parameter + ": " + before + " -> " + r.Yaml();
  } else {
    if (free.empty()) return std::nullopt;
    ParameterInterval r;
    r.parameter = free[static_cast<std::size_t>(random.Int(0, static_cast<int>(free.size()) - 1))];
    for (const auto& row : plant.terms)
      for (const Term& t : row)
        if (t.parameter == r.parameter) r.value = t.coefficient;
    const double v = r.value.value;
    r.lower = MakeDecimal(v - std::fabs(v) * random.LogUniform(0.01, 0.5), 4);
    r.upper = MakeDecimal(v + std::fabs(v) * random.LogUniform(0.01, 0.5), 4);
    w.change = r.parameter + ": no range -> " + r.Yaml();
    w.ranges.push_back(r);
  }
  return w;
}

// Every interval of `old_box` inside the one of `new_box` with the same name, and the boxes
// different (exactly).
bool Contains(const ParameterBox& new_box, const ParameterBox& old_box) {
  bool wider = new_box.size() > old_box.size();
  for (std::size_t k = 0; k < old_box.size(); ++k) {
    bool found = false;
    for (std::size_t j = 0; j < new_box.size(); ++j) {
      if (new_box.names[j] != old_box.names[k]) continue;
      found = true;
      if (new_box.lower[j] > old_box.lower[k] || new_box.upper[j] < old_box.upper[k]) return false;
      wider = wider || new_box.lower[j] < old_box.lower[k] || new_box.upper[j] > old_box.upper[k];
    }
    if (!found) return false;
  }
  return wider;
}

}  // namespace

TamperCase MakeRobustTamper(Tamper kind, const json& honest, const TamperContext& ctx,
                            Random& random) {
  TamperCase t;
  t.kind = kind;
  t.document = honest;
  t.k = 1 + random.LogUniform(1e-6, 9);
  json& cert = t.document["certificate"];
  const Stored h = Read(honest);
  const RandomPlant& plant = *ctx.plant;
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
  const bool robust = ctx.box != nullptr && !ctx.box->empty();

  switch (kind) {
    case Tamper::kRobustPhiNominal: {
      if (!robust) return not_applicable("the spec has no parameter ranges");
      const double old = h.linear.phi;
      double phi = old * t.k;
      bool from_nominal = false;
      if (cert.contains("robust") && cert["robust"].contains("phi_nominal")) {
        const double nominal = DoubleFromJson(cert["robust"]["phi_nominal"]);
        from_nominal = nominal > old;
        if (from_nominal) phi = nominal, t.k = nominal / old;
      }
      cert["phi"] = DoubleToJson(phi);
      t.fields = {"certificate.phi"};
      t.change = "certificate.phi: " + Num(old) + " -> " + Num(phi) +
                 (from_nominal ? " (phi_nominal)" : " (* k)");
      LinearNumbers numbers = h.linear;
      numbers.phi = phi;
      for (const auto& at : *ctx.box) {
        if (!at->vertex) continue;
        const std::string why = RefuteLinear(at->loop, h.R, numbers);
        if (!why.empty()) {
          establish("(c) exact linear witness at a vertex", why + " at " + at->label);
          break;
        }
      }
      break;
    }
    case Tamper::kRobustDeltaBar: {
      if (!robust) return not_applicable("the spec has no parameter ranges");
      const auto nominal = FindDeltaAbove(*ctx.loop, h.R, h.c, 0, random);
      const double w0 = nominal ? nominal->norm : 0;
      const BoxLoop* worst = nullptr;
      double w_v = 0;
      for (const auto& at : *ctx.box) {
        if (!at->vertex) continue;
        if (auto w = FindDeltaAbove(at->loop, h.R, h.c, 0, random); w && w->norm > w_v)
          w_v = w->norm, worst = at.get();
      }
      if (worst == nullptr || !(w_v > w0 * (1 + 1e-6)))
        return not_applicable("no vertex delta witness above the nominal one");
      const double bound = w0 + random.Uniform(0.2, 0.8) * (w_v - w0);
      cert["delta_bar"] = DoubleToJson(bound);
      t.fields = {"certificate.delta_bar"};
      t.k = h.delta_bar / bound;
      t.change = "certificate.delta_bar: " + Num(h.delta_bar) + " -> " + Num(bound) +
                 " (nominal witness " + Num(w0) + ", vertex witness " + Num(w_v) + ")";
      if (!(bound < h.delta_bar)) break;  // not below the claim: uncertain
      if (auto w = FindDeltaAbove(worst->loop, h.R, h.c, bound, random)) {
        establish("(d) delta witness at a vertex above the nominal one",
                  "|delta| > " + Num(bound) + " at " + worst->label + ": " + w->Describe());
      }
      break;
    }
    case Tamper::kRangeWidenedHash:
    case Tamper::kRangeWidenedBypass: {
      const std::optional<Widened> widened = Widen(plant, random);
      if (!widened) return not_applicable("the spec has no parameters");
      t.spec_yaml = SpecWithRanges(plant, widened->ranges);
      t.change = "spec box widened: " + widened->change;
      model::PlantSpec spec;
      try {
        spec = model::ParsePlantSpec(t.spec_yaml, "soak_widened.yaml");
      } catch (const InputError& e) {
        t.why = std::string("the widened spec does not parse: ") + e.what();
        break;  // uncertain
      }
      if (!Contains(BoxOf(spec), BoxOf(*ctx.spec))) {
        t.why = "the widened box does not contain the old one";
        break;
      }
      json& hashes = t.document["spec"];
      const std::string key = hashes.contains("design_sha256") ? "design_sha256" : "sha256";
      if (kind == Tamper::kRangeWidenedHash) {
        t.fields = {"spec." + key};
        const std::string wanted = key == "design_sha256" ? spec.design_hash : spec.hash;
        if (hashes[key].get<std::string>() != wanted)
          establish("(a) not the widened spec's design hash",
                    "the document's spec." + key + " is not the widened spec's");
        break;
      }
      hashes["sha256"] = spec.hash;
      if (hashes.contains("design_sha256")) hashes["design_sha256"] = spec.design_hash;
      const auto box = LoopsOverBox(plant, spec, *ctx.loop, 0, random);
      for (const auto& at : box) {
        const std::string why = RefuteLinear(at->loop, h.R, h.linear);
        if (!why.empty()) {
          t.fields = {"certificate.phi", "certificate.psi", "certificate.lambda_min_R",
                      "certificate.lambda_max_R", "certificate.R"};
          establish("(c) linear witness at a vertex of the widened box", why + " at " + at->label);
          break;
        }
        if (auto w = FindDeltaAbove(at->loop, h.R, h.c, h.delta_bar, random)) {
          t.fields = {"certificate.delta_bar"};
          establish("(d) delta witness at a vertex of the widened box",
                    "|delta| > delta_bar " + Num(h.delta_bar) + " at " + at->label + ": " +
                        w->Describe());
          break;
        }
        if (h.attracting_delta_bar) {
          if (auto w =
                  FindDeltaAbove(at->loop, h.R, *h.attracting_c, *h.attracting_delta_bar, random)) {
            t.fields = {"certificate.region.attracting_delta_bar"};
            establish("(d) attracting delta witness at a vertex of the widened box",
                      "|delta| > attracting_delta_bar " + Num(*h.attracting_delta_bar) + " at " +
                          at->label + ": " + w->Describe());
            break;
          }
        }
      }
      break;
    }
    default:
      return not_applicable("not a robust kind");
  }
  return t;
}

}  // namespace stabilis::soak
