#include "stabilis/certify/certificate_spec.hpp"

#include <yaml-cpp/yaml.h>

#include "stabilis/model/internal/yaml_helpers.hpp"

namespace stabilis::certify {

CertificateSpec ReadCertificateSpec(const model::PlantSpec& spec) {
  using model::yaml::Where;
  const int n = spec.n();
  CertificateSpec c;
  c.S = Eigen::MatrixXd::Identity(n, n);
  const YAML::Node node = model::yaml::SpecRoot(spec)["certificate"];
  if (!node) return c;
  const std::string& file = spec.file;
  model::yaml::CheckedKeys(file, node, "certificate", {"psi", "S", "eta_form"});
  if (node["psi"]) {
    c.psi = model::yaml::ScalarDouble(file, node["psi"], "psi");
    if (!(*c.psi > 0)) throw InputError(Where(file, node["psi"]), "psi must be > 0");
  }
  if (const YAML::Node s = node["S"]) {
    if (s.IsScalar() && s.Scalar() == "identity") {
      // default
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
      throw InputError(Where(file, s), "S must be 'identity', a list of " + std::to_string(n) +
                                           " diagonal entries, or " + std::to_string(n) + " rows");
    }
  }
  if (const YAML::Node f = node["eta_form"]) {
    if (!f.IsScalar() || !StringToEtaForm(f.Scalar(), &c.eta_form)) {
      throw InputError(Where(file, f), "eta_form must be 'norm'");
    }
    if (c.eta_form != EtaForm::kNorm) {
      throw InputError(Where(file, f),
                       "eta_form: quadratic (the paper's eta = dbar' R dbar / psi) needs componentwise bounds of "
                       "the remainder, which the region proof does not produce; only 'norm' (eta = lambda_max(R) "
                       "dbar^2 / psi) is implemented for a design");
    }
  }
  return c;
}

}  // namespace stabilis::certify
