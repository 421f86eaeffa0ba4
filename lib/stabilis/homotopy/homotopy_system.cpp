#include "stabilis/homotopy/homotopy_system.hpp"

#include "stabilis/model/error.hpp"

#include <stdexcept>
#include <string>

namespace stabilis::homotopy {

double Binomial(int n, int k) {
  double c = 1;
  for (int i = 1; i <= k; ++i) c = c * (n - k + i) / i;
  return c;
}

namespace {
// The binomial coefficient as an exact GiNaC integer (no float enters the expressions).
GiNaC::ex ExactBinomial(int n, int k) { return GiNaC::numeric(static_cast<long>(Binomial(n, k))); }
}  // namespace

HomotopySystem::HomotopySystem(const AffineModel& model, const FeedbackLinearization& fl)
    : n_(model.n()), m_(model.m()), r_max_(fl.max_degree), x_(model.x), u_(model.u) {
  if (fl.status == FeedbackLinearizationStatus::kNoRelativeDegree) {
    throw PreconditionError("HomotopySystem: an output has no relative degree");
  }
  r_ = fl.relative_degrees();
  for (int j = 0; j < m_; ++j) {
    offset_.push_back(static_cast<int>(z_.size()));
    for (int k = 0; k < r_[static_cast<size_t>(j)]; ++k) {
      std::string name = "eta" + std::to_string(j + 1);
      if (k > 0) name += "_d" + std::to_string(k);
      z_.emplace_back(name);
    }
  }
  for (int l = 0; l < r_max_; ++l) {
    Lambda_.emplace_back(l == 0 ? std::string("lambda") : "lambda_d" + std::to_string(l));
  }
  w_ = GiNaC::symbol("lambda_d" + std::to_string(r_max_));
  const GiNaC::ex lambda = Lambda_[0];

  A_ = model::ExprMatrix(m_, m_ + 1);
  B_.assign(static_cast<size_t>(m_), GiNaC::ex(0));
  H_.assign(z_.size(), GiNaC::ex(0));
  for (int j = 0; j < m_; ++j) {
    const int r = r_[static_cast<size_t>(j)];
    const auto& Lf = fl.outputs[static_cast<size_t>(j)].Lf_h;  // L_f^k h_j, k = 0..r
    auto eta = [&](int k) -> GiNaC::ex { return z_[static_cast<size_t>(z_index(j, k))]; };
    // λ^(l) (y_j^(q) − η_j^(q)) for q < r: both are state functions.
    auto mixed = [&](int l, int q) -> GiNaC::ex {
      return Lambda_[static_cast<size_t>(l)] * (Lf[static_cast<size_t>(q)] - eta(q));
    };
    for (int k = 0; k < r; ++k) {  // H_j^(k), k < r_j
      GiNaC::ex Hk = (1 - lambda) * eta(k) + lambda * Lf[static_cast<size_t>(k)];
      for (int l = 1; l <= k; ++l) Hk += ExactBinomial(k, l) * mixed(l, k - l);
      H_[static_cast<size_t>(z_index(j, k))] = Hk;
    }
    for (int i = 0; i < m_; ++i) {
      A_(j, i) = GiNaC::normal(lambda * fl.A(j, i) + (i == j ? 1 - lambda : GiNaC::ex(0)));
    }
    A_(j, m_) = r == r_max_ ? Lf[0] - eta(0) : GiNaC::ex(0);
    GiNaC::ex Bj = lambda * fl.B[static_cast<size_t>(j)];
    for (int l = 1; l < r; ++l) Bj += ExactBinomial(r, l) * mixed(l, r - l);
    if (r < r_max_) Bj += mixed(r, 0);
    B_[static_cast<size_t>(j)] = Bj;
  }
  for (auto& Hk : H_) Hk = Hk.expand();  // H^(k) for k < r: small polynomials in z, Λ

  std::vector<GiNaC::symbol> inputs = x_;
  inputs.insert(inputs.end(), z_.begin(), z_.end());
  inputs.insert(inputs.end(), Lambda_.begin(), Lambda_.end());
  std::vector<GiNaC::ex> outputs = A_.entries;
  outputs.insert(outputs.end(), B_.begin(), B_.end());
  outputs.insert(outputs.end(), H_.begin(), H_.end());
  tape_ = model::Tape::Compile(outputs, inputs);
  inputs_.assign(inputs.size(), 0.0);
  values_.assign(outputs.size(), 0.0);
}

void HomotopySystem::Evaluate(const Eigen::VectorXd& x, const Eigen::VectorXd& z,
                              const Eigen::VectorXd& Lambda, Eigen::MatrixXd* A, Eigen::VectorXd* B,
                              Eigen::VectorXd* H) {
  const int nzv = nz();
  for (int k = 0; k < n_; ++k) inputs_[static_cast<size_t>(k)] = x(k);
  for (int k = 0; k < nzv; ++k) inputs_[static_cast<size_t>(n_ + k)] = z(k);
  for (int l = 0; l < r_max_; ++l) inputs_[static_cast<size_t>(n_ + nzv + l)] = Lambda(l);
  tape_.Evaluate(inputs_.data(), values_.data());
  A->resize(m_, m_ + 1);
  B->resize(m_);
  size_t at = 0;
  for (int j = 0; j < m_; ++j) {
    for (int i = 0; i <= m_; ++i) (*A)(j, i) = values_[at++];
  }
  for (int j = 0; j < m_; ++j) (*B)(j) = values_[at++];
  if (H != nullptr) {
    H->resize(nzv);
    for (int k = 0; k < nzv; ++k) (*H)(k) = values_[at++];
  }
}

void HomotopySystem::ControllerDerivative(const Eigen::VectorXd& z, const Eigen::VectorXd& Lambda,
                                          const Eigen::VectorXd& control, Eigen::VectorXd* z_dot,
                                          Eigen::VectorXd* Lambda_dot) const {
  z_dot->resize(nz());
  for (int j = 0; j < m_; ++j) {
    const int r = r_[static_cast<size_t>(j)];
    for (int k = 0; k + 1 < r; ++k) (*z_dot)(z_index(j, k)) = z(z_index(j, k + 1));
    (*z_dot)(z_index(j, r - 1)) = control(j);  // η_j^(r_j) = u_j (eq. (7))
  }
  Lambda_dot->resize(r_max_);
  for (int l = 0; l + 1 < r_max_; ++l) (*Lambda_dot)(l) = Lambda(l + 1);
  (*Lambda_dot)(r_max_ - 1) = control(m_);  // λ^(r_max) = w
}

}  // namespace stabilis::homotopy
