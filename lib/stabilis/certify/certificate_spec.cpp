#include "stabilis/certify/certificate_spec.hpp"

#include <fmt/core.h>
#include <yaml-cpp/yaml.h>

#include <cmath>

#include "stabilis/model/internal/yaml_helpers.hpp"

namespace stabilis::certify {

CertificateSpec ReadCertificateSpec(const model::PlantSpec& spec) {
  using model::yaml::Where;
  const int n = spec.n();
  CertificateSpec c;
  c.S = Eigen::MatrixXd::Identity(n, n);
  c.S_where = {spec.file, 1, 1};
  const YAML::Node node = model::yaml::SpecRoot(spec)["certificate"];
  if (!node) return c;
  c.S_where = Where(spec.file, node);
  const std::string& file = spec.file;
  model::yaml::CheckedKeys(file, node, "certificate", {"psi", "S", "eta_form"});
  if (node["psi"]) {
    c.psi = model::yaml::ScalarDouble(file, node["psi"], "psi");
    if (!(*c.psi > 0)) throw InputError(Where(file, node["psi"]), "psi must be > 0");
  }
  if (const YAML::Node s = node["S"]) {
    c.S_where = Where(file, s);
    c.S_rule = CertificateSpec::SRule::kGiven;
    if (s.IsScalar() && s.Scalar() == "identity") {
      c.S_rule = CertificateSpec::SRule::kIdentity;
    } else if (s.IsScalar() && s.Scalar() == "optimize") {
      c.S_rule = CertificateSpec::SRule::kOptimize;  // searched by the design (shape_search.hpp)
    } else if (s.IsScalar() && s.Scalar() == "scaled") {
      c.S_rule = CertificateSpec::SRule::kScaled;  // resolved at the operating point
    } else if (s.IsSequence() && static_cast<int>(s.size()) == n && s[0].IsScalar()) {
      for (int i = 0; i < n; ++i) {
        c.S(i, i) = model::yaml::ScalarDouble(file, s[i], "a diagonal entry of S");
        if (!(c.S(i, i) > 0)) throw InputError(Where(file, s[i]), "S must be positive definite");
      }
    } else if (s.IsSequence() && static_cast<int>(s.size()) == n) {
      for (int i = 0; i < n; ++i) {
        if (!s[i].IsSequence() || static_cast<int>(s[i].size()) != n) {
          throw InputError(Where(file, s[i]), "each row of S must have " + std::to_string(n) + " entries");
        }
        for (int j = 0; j < n; ++j) c.S(i, j) = model::yaml::ScalarDouble(file, s[i][j], "an entry of S");
      }
      if (!c.S.isApprox(c.S.transpose(), 0.0)) throw InputError(Where(file, s), "S must be symmetric");
      Eigen::LLT<Eigen::MatrixXd> llt(c.S);
      if (llt.info() != Eigen::Success) throw InputError(Where(file, s), "S must be positive definite");
    } else {
      throw InputError(Where(file, s), "S must be 'identity', 'scaled', 'optimize', a list of " + std::to_string(n) +
                                           " diagonal entries, or " + std::to_string(n) + " rows");
    }
  }
  if (const YAML::Node f = node["eta_form"]) {
    if (!f.IsScalar() || !StringToEtaForm(f.Scalar(), &c.eta_form)) {
      throw InputError(Where(file, f), "eta_form must be 'norm'");
    }
    if (c.eta_form != EtaForm::kNorm) {
      throw InputError(Where(file, f),
                       "eta_form: quadratic (eta = dbar' R dbar / psi) needs componentwise bounds of "
                       "the remainder, which the region proof does not produce; only 'norm' (eta = lambda_max(R) "
                       "dbar^2 / psi) is implemented for a design");
    }
  }
  return c;
}

std::vector<StateScale> StateScales(const model::PlantSpec& spec, const Eigen::VectorXd& x_star) {
  std::vector<StateScale> scales(spec.states.size());
  for (std::size_t i = 0; i < spec.states.size(); ++i) {
    const std::optional<model::Bounds>& b = spec.states[i].bounds;
    const double x = i < static_cast<std::size_t>(x_star.size()) ? x_star(static_cast<Eigen::Index>(i)) : 0.0;
    if (b && std::isfinite(b->lower) && std::isfinite(b->upper) && b->upper > b->lower) {
      scales[i] = {(b->upper - b->lower) / 2, StateScale::From::kBounds};
    } else if (std::isfinite(x) && x != 0.0) {
      scales[i] = {std::fabs(x), StateScale::From::kOperatingPoint};
    }
  }
  return scales;
}

namespace {

std::string ScaleText(const model::Variable& v, const StateScale& s) {
  return fmt::format("{} {:.4g}{}{} ({})", v.name, s.value, v.unit.empty() ? "" : " ", v.unit,
                     s.from == StateScale::From::kBounds ? "half its bounds' width" : "|x*|");
}

}  // namespace

void ResolveCertificateSpec(const model::PlantSpec& spec, const Eigen::VectorXd& x_star, CertificateSpec* c) {
  if (c->S_rule != CertificateSpec::SRule::kScaled) return;
  const std::vector<StateScale> scales = StateScales(spec, x_star);
  c->S = Eigen::MatrixXd::Zero(spec.n(), spec.n());
  for (std::size_t i = 0; i < scales.size(); ++i) {
    if (scales[i].from == StateScale::From::kNone) {
      throw InputError(c->S_where, fmt::format("S: scaled needs a scale for every state, and state '{}' has none: "
                                               "its operating point is 0 and it has no finite bounds (give it "
                                               "bounds, or S as a list of diagonal entries)",
                                               spec.states[i].name));
    }
    const auto k = static_cast<Eigen::Index>(i);
    c->S(k, k) = 1.0 / (scales[i].value * scales[i].value);
  }
}

std::string DescribeS(const model::PlantSpec& spec, const Eigen::VectorXd& x_star, const CertificateSpec& c) {
  switch (c.S_rule) {
    case CertificateSpec::SRule::kIdentity: return "S = I";
    case CertificateSpec::SRule::kGiven: return "S as given in the spec";
    case CertificateSpec::SRule::kOptimize: return "S searched for the largest certified ball";
    case CertificateSpec::SRule::kScaled: break;
  }
  const std::vector<StateScale> scales = StateScales(spec, x_star);
  std::string text = "S = diag(1/s_i^2), scaled by";
  for (std::size_t i = 0; i < scales.size(); ++i) text += (i ? ", " : " ") + ScaleText(spec.states[i], scales[i]);
  return text;
}

std::string MixedScaleNote(const model::PlantSpec& spec, const Eigen::VectorXd& x_star, const CertificateSpec& c) {
  if (c.S_rule != CertificateSpec::SRule::kIdentity) return "";
  const std::vector<StateScale> scales = StateScales(spec, x_star);
  std::size_t lo = scales.size(), hi = scales.size();
  for (std::size_t i = 0; i < scales.size(); ++i) {
    if (scales[i].from == StateScale::From::kNone) continue;
    if (lo == scales.size() || scales[i].value < scales[lo].value) lo = i;
    if (hi == scales.size() || scales[i].value > scales[hi].value) hi = i;
  }
  if (lo == scales.size() || !(scales[hi].value >= 100 * scales[lo].value)) return "";
  return fmt::format("the states' scales differ by {:.3g}x ({} against {}): with S = I the certificate's shape, "
                     "its region and its ball radius are dominated by the largest-scaled state, {}, and say little "
                     "about {}; certificate.S: scaled makes S the identity in each state's own scale",
                     scales[hi].value / scales[lo].value, ScaleText(spec.states[hi], scales[hi]),
                     ScaleText(spec.states[lo], scales[lo]), spec.states[hi].name, spec.states[lo].name);
}

}  // namespace stabilis::certify
