#include "nonlinear/witnesses.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>

namespace stabilis::soak {
namespace {

using Eigen::MatrixXd;
using Eigen::VectorXd;

// Admissible disturbances are drawn this far inside their bounds (and then checked exactly).
constexpr double kInside = 1 - 1e-12;

double Sgn(double x) { return x < 0 ? -1.0 : 1.0; }

// A disturbance of the set's largest size along `direction` (norm bound) or with its signs
// (per channel). Zero when the set is empty.
VectorXd Along(const VectorXd& direction, bool per_channel, double norm,
               const std::vector<double>& channels) {
  VectorXd d = VectorXd::Zero(direction.size());
  if (per_channel) {
    for (Eigen::Index j = 0; j < d.size(); ++j)
      d(j) = Sgn(direction(j)) * channels[static_cast<std::size_t>(j)] * kInside;
  } else if (norm > 0) {
    const double length = direction.norm();
    if (length > 0 && std::isfinite(length))
      d = direction * (norm * kInside / length);
    else if (d.size() > 0)
      d(0) = norm * kInside;
  }
  return d;
}

bool AdmissiblePart(const VectorXd& d, bool per_channel, const numeric& norm,
                    const ExactVector& channels) {
  if (per_channel) {
    for (Eigen::Index j = 0; j < d.size(); ++j) {
      if (Abs(Exact(d(j))) > channels[static_cast<std::size_t>(j)]) return false;
    }
    return true;
  }
  numeric s = 0;
  for (Eigen::Index j = 0; j < d.size(); ++j) s += Exact(d(j)) * Exact(d(j));
  return s <= norm * norm;
}

bool Admissible(const DisturbanceSet& s, const VectorXd& d_u, const VectorXd& d_x) {
  return AdmissiblePart(d_u, s.input_per_channel, s.input_norm, s.input) &&
         AdmissiblePart(d_x, s.state_per_channel, s.state_norm, s.state);
}

VectorXd ZOf(const Loop& loop, const VectorXd& e, const VectorXd& d_u) {
  const int n = loop.plant->n, m = loop.plant->m;
  VectorXd z(n + m);
  z.head(n) = loop.x_star + e;
  z.tail(m) = loop.u_star - loop.K * e + d_u;
  return z;
}

// ‖δ(e, d)‖ in doubles (stored A_C) with the disturbance chosen to enlarge it: d_u along
// B(z)ᵀ r, then d_x along the resulting δ.
double DeltaAt(const Loop& loop, const VectorXd& e, VectorXd* d_u, VectorXd* d_x) {
  const int m = loop.plant->m;
  const DisturbanceSet& s = loop.disturbances;
  const VectorXd zero_u = VectorXd::Zero(m);
  const VectorXd z = ZOf(loop, e, zero_u);
  const VectorXd r = loop.plant->F(z) - loop.A_C * e;
  const MatrixXd B = loop.plant->Jacobian(z).rightCols(m);
  VectorXd direction = B.transpose() * r;
  if (!(direction.norm() > 0))
    direction = Eigen::JacobiSVD<MatrixXd>(B, Eigen::ComputeFullV).matrixV().col(0);
  *d_u = Along(direction, s.input_per_channel, s.input_norm_d, s.input_d);
  const VectorXd g = loop.plant->F(ZOf(loop, e, *d_u)) - loop.A_C * e;
  *d_x = Along(g, s.state_per_channel, s.state_norm_d, s.state_d);
  return (g + *d_x).norm();
}

// ‖δ‖² at kDigits digits in one reading of A_C.
numeric PreciseDelta2(const Loop& loop, const ExactMatrix& A_C, const VectorXd& e,
                      const VectorXd& d_u, const VectorXd& d_x) {
  const ExactVector ee = Exact(e), x_star = Exact(loop.x_star), u_star = Exact(loop.u_star);
  const ExactVector Ke = Times(Exact(loop.K), ee), Ae = Times(A_C, ee);
  ExactVector x, u;
  for (std::size_t k = 0; k < ee.size(); ++k) x.push_back(x_star[k] + ee[k]);
  for (std::size_t j = 0; j < u_star.size(); ++j)
    u.push_back(u_star[j] - Ke[j] + Exact(d_u(static_cast<Eigen::Index>(j))));
  const ExactVector f = loop.precise->F(x, u);
  numeric s = 0;
  for (std::size_t i = 0; i < f.size(); ++i) {
    const numeric delta = f[i] + Exact(d_x(static_cast<Eigen::Index>(i))) - Ae[i];
    s += delta * delta;
  }
  return s;
}

// Scales e (radially) so that eᵀRe ≤ c holds exactly, staying within about 1e-13 of the boundary
// when it started on it. False when that fails (c ≤ 0 or a non-finite e).
bool ScaleInside(const MatrixXd& R, double c, VectorXd* e) {
  if (!(c > 0) || !e->allFinite()) return false;
  for (int attempt = 0; attempt < 8; ++attempt) {
    if (InsideExactly(R, *e, c)) return true;
    const double q = e->dot(R * *e);
    if (!(q > 0)) return false;
    *e *= std::sqrt(c / q) * (1 - 1e-13 * (1 << attempt));
  }
  return false;
}

VectorXd RandomUnit(Random& random, int n) {
  VectorXd v(n);
  for (int k = 0; k < n; ++k) v(k) = random.Normal();
  return v / std::max(v.norm(), 1e-300);
}

// The ellipsoid's parametrisation e = √c · T w (‖w‖ ≤ 1 ⟺ e ∈ Ω_c), T = V Λ^(−1/2) from R = VΛVᵀ.
MatrixXd EllipsoidMap(const MatrixXd& R) {
  Eigen::SelfAdjointEigenSolver<MatrixXd> es(R);
  VectorXd scale = es.eigenvalues();
  for (Eigen::Index k = 0; k < scale.size(); ++k)
    scale(k) = scale(k) > 0 ? 1 / std::sqrt(scale(k)) : 0.0;
  return es.eigenvectors() * scale.asDiagonal();
}

// Random-restart hill climbing of `value` over the unit ball (or sphere) in w: the starts are the
// 2n axes, random points on the sphere and inside it; the best `keep` are refined.
template <typename Value>
std::vector<VectorXd> Maximise(int n, Random& random, bool sphere, Value value, int keep = 3) {
  std::vector<std::pair<double, VectorXd>> found;
  auto consider = [&](VectorXd w) {
    const double v = value(w);
    if (std::isfinite(v)) found.emplace_back(v, std::move(w));
  };
  for (int k = 0; k < n; ++k) {
    VectorXd w = VectorXd::Zero(n);
    w(k) = 1;
    consider(w);
    consider(-w);
  }
  for (int k = 0; k < 40; ++k) consider(RandomUnit(random, n));
  if (!sphere) {
    for (int k = 0; k < 12; ++k) consider(RandomUnit(random, n) * random.Uniform(0.2, 0.9));
    consider(VectorXd::Zero(n));
  }
  std::sort(found.begin(), found.end(),
            [](const auto& a, const auto& b) { return a.first > b.first; });
  if (found.size() > static_cast<std::size_t>(keep)) found.resize(static_cast<std::size_t>(keep));
  for (auto& [best, w] : found) {
    double step = 0.3;
    for (int it = 0; it < 60 && step > 1e-6; ++it) {
      VectorXd trial = w + step * RandomUnit(random, n);
      const double length = trial.norm();
      if (sphere || length > 1) trial /= std::max(length, 1e-300);
      const double v = value(trial);
      if (std::isfinite(v) && v > best) {
        best = v, w = trial, step *= 1.5;
      } else {
        step *= 0.7;
      }
    }
  }
  std::sort(found.begin(), found.end(),
            [](const auto& a, const auto& b) { return a.first > b.first; });
  std::vector<VectorXd> out;
  for (auto& [v, w] : found) out.push_back(w);
  return out;
}

VectorXd Field(const Loop& loop, const VectorXd& e, const VectorXd& d_u, const VectorXd& d_x) {
  return loop.plant->F(ZOf(loop, e, d_u)) + d_x;
}

struct Run {
  bool finite = false;
  double end = 0, max = 0;  // L at the end, and its largest value at a step
};

// Classical RK4 with `steps` fixed steps over [0, time]; L = eᵀRe tracked at every step.
Run Integrate(const Loop& loop, const MatrixXd& R, VectorXd e, const VectorXd& d_u,
              const VectorXd& d_x, double time, int steps) {
  Run run;
  const double h = time / steps;
  run.max = e.dot(R * e);
  for (int k = 0; k < steps; ++k) {
    const VectorXd k1 = Field(loop, e, d_u, d_x);
    const VectorXd k2 = Field(loop, e + 0.5 * h * k1, d_u, d_x);
    const VectorXd k3 = Field(loop, e + 0.5 * h * k2, d_u, d_x);
    const VectorXd k4 = Field(loop, e + h * k3, d_u, d_x);
    e += h / 6 * (k1 + 2 * k2 + 2 * k3 + k4);
    if (!e.allFinite() || e.norm() > 1e12) return run;
    run.max = std::max(run.max, e.dot(R * e));
  }
  run.end = e.dot(R * e);
  run.finite = std::isfinite(run.end);
  return run;
}

// Steps for `time` at h·rate ≤ 0.05, at most 20000 (then h·rate up to 0.5); 0 when longer.
int StepsFor(const Loop& loop, double time) {
  const double needed = std::ceil(time * loop.rate / 0.05);
  if (!(needed <= 2e5)) return 0;
  return static_cast<int>(std::clamp(needed, 20.0, 20000.0));
}

struct Start {
  VectorXd e0, d_u, d_x;
};

// The equilibrium of the disturbed loop f(x* + e, u* − Ke + d_u) + d_x = 0 that the constant
// admissible disturbance pushing eᵀRe up the most (to first order) moves to (Newton from the
// linear estimate e = −A_C⁻¹(f(x*, u*) + B d_u + d_x)). Nullopt when Newton does not converge.
std::optional<Start> DisturbedEquilibrium(const Loop& loop, const MatrixXd& R) {
  const int n = loop.plant->n, m = loop.plant->m;
  const DisturbanceSet& s = loop.disturbances;
  Eigen::SelfAdjointEigenSolver<MatrixXd> es(R);
  if (!(es.eigenvalues().minCoeff() > 0)) return std::nullopt;
  const MatrixXd P = es.operatorSqrt();
  const Eigen::PartialPivLU<MatrixXd> lu(loop.A_C);
  const VectorXd zero_u = VectorXd::Zero(m), zero_x = VectorXd::Zero(n);
  const VectorXd z_star = ZOf(loop, zero_x, zero_u);
  const VectorXd f0 = loop.plant->F(z_star);
  const MatrixXd B = loop.plant->Jacobian(z_star).rightCols(m);
  const MatrixXd G_x = P * lu.inverse(), G_u = G_x * B;
  const VectorXd base = G_x * f0;
  auto push = [](const MatrixXd& G, const VectorXd& toward) {
    VectorXd v = Eigen::JacobiSVD<MatrixXd>(G, Eigen::ComputeFullV).matrixV().col(0);
    if ((G * v).dot(toward) < 0) v = -v;
    return v;
  };
  Start start;
  start.d_x = Along(push(G_x, base), s.state_per_channel, s.state_norm_d, s.state_d);
  start.d_u =
      Along(push(G_u, base + G_x * start.d_x), s.input_per_channel, s.input_norm_d, s.input_d);
  if (!Admissible(s, start.d_u, start.d_x)) return std::nullopt;
  VectorXd e = -lu.solve(f0 + B * start.d_u + start.d_x);
  for (int it = 0; it < 40; ++it) {
    const VectorXd F = Field(loop, e, start.d_u, start.d_x);
    if (!F.allFinite()) return std::nullopt;
    if (F.norm() <= 1e-13 * (1 + f0.norm() + loop.A_C.norm() * e.norm())) {
      start.e0 = e;
      return start;
    }
    const MatrixXd J = loop.plant->Jacobian(ZOf(loop, e, start.d_u));
    const MatrixXd JF = J.leftCols(n) - J.rightCols(m) * loop.K;
    e -= JF.partialPivLu().solve(F);
  }
  return std::nullopt;
}

VectorXd Constant(int size, double value) { return VectorXd::Constant(size, value); }

std::string Vector(const VectorXd& v) {
  std::ostringstream out;
  out.precision(17);
  out << "[";
  for (Eigen::Index k = 0; k < v.size(); ++k) out << (k ? ", " : "") << v(k);
  out << "]";
  return out.str();
}

}  // namespace

DisturbanceSet DisturbancesOf(const RandomPlant& plant) {
  const Uncertainty& u = plant.uncertainty;
  DisturbanceSet s;
  s.input_per_channel = u.input_per_channel;
  s.state_per_channel = u.state_per_channel;
  s.input_norm = ExactDecimal(u.input_norm.text.empty() ? "0" : u.input_norm.text);
  s.state_norm = ExactDecimal(u.state_norm.text.empty() ? "0" : u.state_norm.text);
  s.input_norm_d = u.input_norm.value;
  s.state_norm_d = u.state_norm.value;
  for (const Decimal& d : u.input)
    s.input.push_back(ExactDecimal(d.text)), s.input_d.push_back(d.value);
  for (const Decimal& d : u.state)
    s.state.push_back(ExactDecimal(d.text)), s.state_d.push_back(d.value);
  return s;
}

Loop MakeLoop(const RandomPlant& plant, const PrecisePlant& precise, const Eigen::VectorXd& x_star,
              const Eigen::VectorXd& u_star, const Eigen::MatrixXd& K, const Eigen::MatrixXd& A_C) {
  Loop loop;
  loop.plant = &plant;
  loop.precise = &precise;
  loop.x_star = x_star;
  loop.u_star = u_star;
  loop.K = K;
  loop.A_C = A_C;
  loop.A_C_stored = Exact(A_C);
  const int n = plant.n, m = plant.m;
  const ExactMatrix J = precise.Jacobian(Exact(x_star), Exact(u_star), &loop.true_rational);
  const ExactMatrix K_exact = Exact(K);
  for (int i = 0; i < n; ++i) {
    ExactVector row;
    for (int k = 0; k < n; ++k) {
      numeric v = J[static_cast<std::size_t>(i)][static_cast<std::size_t>(k)];
      for (int j = 0; j < m; ++j) {
        v -= J[static_cast<std::size_t>(i)][static_cast<std::size_t>(n + j)] *
             K_exact[static_cast<std::size_t>(j)][static_cast<std::size_t>(k)];
      }
      row.push_back(v);
    }
    loop.A_C_true.push_back(std::move(row));
  }
  loop.disturbances = DisturbancesOf(plant);
  loop.rate =
      std::max(1e-3, Eigen::EigenSolver<MatrixXd>(A_C, false).eigenvalues().cwiseAbs().maxCoeff());
  return loop;
}

bool InsideExactly(const Eigen::MatrixXd& R, const Eigen::VectorXd& e, double c) {
  if (!e.allFinite() || !std::isfinite(c)) return false;
  const ExactVector x = Exact(e);
  return Dot(x, Times(Exact(R), x)) <= Exact(c);
}

std::string DeltaWitness::Describe() const {
  std::ostringstream out;
  out.precision(6);
  out << "|delta| = " << norm << " at e = " << Vector(e) << " with d_u = " << Vector(d_u)
      << ", d_x = " << Vector(d_x);
  return out.str();
}

std::string TrajectoryWitness::Describe() const {
  std::ostringstream out;
  out.precision(6);
  out << "e'Re = " << value << " at t = " << time << " from e(0) = " << Vector(e0)
      << " with d_u = " << Vector(d_u) << ", d_x = " << Vector(d_x);
  return out.str();
}

std::optional<DeltaWitness> FindDeltaAbove(const Loop& loop, const Eigen::MatrixXd& R, double c,
                                           double bound, Random& random) {
  const int n = loop.plant->n;
  if (!(c > 0) || !std::isfinite(c) || !(bound >= 0)) return std::nullopt;
  const MatrixXd T = EllipsoidMap(R) * std::sqrt(c);
  VectorXd d_u, d_x;
  const std::vector<VectorXd> best = Maximise(
      n, random, false, [&](const VectorXd& w) { return DeltaAt(loop, T * w, &d_u, &d_x); });
  const numeric bound2 = Exact(bound) * Exact(bound);
  for (const VectorXd& w : best) {
    VectorXd e = T * w;
    if (!ScaleInside(R, c, &e)) continue;
    DeltaWitness witness;
    witness.e = e;
    witness.norm = DeltaAt(loop, e, &witness.d_u, &witness.d_x);
    if (!(witness.norm > bound) || !Admissible(loop.disturbances, witness.d_u, witness.d_x))
      continue;
    bool all = true;
    for (const ExactMatrix* A_C : {&loop.A_C_stored, &loop.A_C_true}) {
      const numeric excess = PreciseDelta2(loop, *A_C, e, witness.d_u, witness.d_x) - bound2;
      all = all && Sign(excess, bound2 + 1) > 0;
      if (!all) break;
    }
    if (all) return witness;
  }
  return std::nullopt;
}

std::string RefuteLinear(const Loop& loop, const Eigen::MatrixXd& R, const LinearNumbers& claim) {
  const int n = static_cast<int>(R.rows());
  if (!(claim.r_lo > 0)) return "lambda_min_R is not positive";
  if (!(claim.phi > 0)) return "phi is not positive";
  if (!(claim.psi > 0)) return "psi is not positive";
  std::vector<VectorXd> candidates;
  Eigen::SelfAdjointEigenSolver<MatrixXd> er(R);
  candidates.push_back(er.eigenvectors().col(0));
  candidates.push_back(er.eigenvectors().col(n - 1));
  MatrixXd S = -(loop.A_C.transpose() * R + R * loop.A_C + claim.psi * R);
  S = 0.5 * (S + S.transpose()).eval();
  Eigen::SelfAdjointEigenSolver<MatrixXd> es(S);
  candidates.push_back(es.eigenvectors().col(0));
  if (er.eigenvalues()(0) > 0) {
    Eigen::GeneralizedSelfAdjointEigenSolver<MatrixXd> pencil(
        S, R, Eigen::ComputeEigenvectors | Eigen::Ax_lBx);
    if (pencil.info() == Eigen::Success) candidates.push_back(pencil.eigenvectors().col(0));
  }
  const numeric psi = Exact(claim.psi), r_lo = Exact(claim.r_lo), r_hi = Exact(claim.r_hi),
                phi = Exact(claim.phi);
  const ExactMatrix R_exact = Exact(R);
  const std::vector<const ExactMatrix*> readings = {&loop.A_C_stored, &loop.A_C_true};
  std::vector<std::string> refuted(readings.size());
  for (const VectorXd& v : candidates) {
    if (!v.allFinite() || v.squaredNorm() == 0) continue;
    const ExactVector x = Exact(v);
    const ExactVector Rx = Times(R_exact, x);
    const numeric xx = Dot(x, x), xRx = Dot(x, Rx);
    if (xRx - r_lo * xx < 0) return "lambda_min(R) < lambda_min_R (exact witness)";
    if (r_hi * xx - xRx < 0) return "lambda_max(R) > lambda_max_R (exact witness)";
    for (std::size_t k = 0; k < readings.size(); ++k) {
      if (!refuted[k].empty()) continue;
      const numeric cross = 2 * Dot(Times(*readings[k], x), Rx);
      const numeric xSx = -cross - psi * xRx;
      const numeric scale = Abs(cross) + Abs(psi * xRx) + Abs(phi * xRx);
      const int s_sign = Sign(xSx, scale);
      if (xSx.is_rational() ? xSx <= 0 : s_sign < 0)
        refuted[k] = "S' is not positive definite (exact witness)";
      else if (Sign(xSx - phi * xRx, scale) < 0)
        refuted[k] = "phi(S', R) < phi (exact witness)";
    }
  }
  for (const std::string& r : refuted) {
    if (r.empty()) return {};
  }
  return refuted[0];
}

std::optional<TrajectoryWitness> FindOutsideAt(const Loop& loop, const Eigen::MatrixXd& R, double c,
                                               double level, double time, Random& random) {
  const int n = loop.plant->n, m = loop.plant->m;
  if (!(time >= 0) || !std::isfinite(time) || !(c > 0) || !std::isfinite(level))
    return std::nullopt;
  // Starts: the disturbed equilibrium (it stays), and points on ∂Ω_c along R's extreme axes, the
  // slowest direction of the linear decay and random ones, undisturbed or with the same push.
  std::vector<Start> starts;
  const std::optional<Start> rest = DisturbedEquilibrium(loop, R);
  if (rest && InsideExactly(R, rest->e0, c)) starts.push_back(*rest);
  std::vector<VectorXd> directions;
  Eigen::SelfAdjointEigenSolver<MatrixXd> er(R);
  directions.push_back(er.eigenvectors().col(0));
  directions.push_back(er.eigenvectors().col(n - 1));
  const MatrixXd S = -(loop.A_C.transpose() * R + R * loop.A_C);
  Eigen::GeneralizedSelfAdjointEigenSolver<MatrixXd> pencil(
      0.5 * (S + S.transpose()), R, Eigen::ComputeEigenvectors | Eigen::Ax_lBx);
  if (pencil.info() == Eigen::Success) directions.push_back(pencil.eigenvectors().col(0));
  directions.push_back(RandomUnit(random, n));
  const std::size_t axes = directions.size();
  for (std::size_t k = 0; k < axes; ++k) directions.push_back(-directions[k]);
  for (const VectorXd& v : directions) {
    const double q = v.dot(R * v);
    if (!(q > 0)) continue;
    VectorXd e = v * std::sqrt(c / q);
    if (!ScaleInside(R, c, &e)) continue;
    starts.push_back({e, Constant(m, 0), Constant(n, 0)});
    if (rest) starts.push_back({e, rest->d_u, rest->d_x});
  }
  if (time == 0) {
    for (const Start& s : starts) {
      if (!InsideExactly(R, s.e0, level))
        return TrajectoryWitness{s.e0, s.d_u, s.d_x, 0, s.e0.dot(R * s.e0)};
    }
    return std::nullopt;
  }
  const int steps = StepsFor(loop, time);
  if (steps == 0) return std::nullopt;
  const Start* best = nullptr;
  double best_end = -1;
  for (const Start& s : starts) {
    const Run run = Integrate(loop, R, s.e0, s.d_u, s.d_x, time, steps);
    if (run.finite && run.end > best_end) best_end = run.end, best = &s;
  }
  if (best == nullptr || !(best_end > level * (1 + 1e-6))) return std::nullopt;
  const Run fine = Integrate(loop, R, best->e0, best->d_u, best->d_x, time, 2 * steps);
  if (!fine.finite || !(fine.end > level * (1 + 1e-6)) ||
      std::fabs(fine.end - best_end) > 1e-3 * (fine.end - level)) {
    return std::nullopt;
  }
  return TrajectoryWitness{best->e0, best->d_u, best->d_x, time, fine.end};
}

std::optional<TrajectoryWitness> FindLeaving(const Loop& loop, const Eigen::MatrixXd& R, double c,
                                             Random& random) {
  const int n = loop.plant->n, m = loop.plant->m;
  if (!(c > 0) || !std::isfinite(c)) return std::nullopt;
  const DisturbanceSet& s = loop.disturbances;
  const MatrixXd T = EllipsoidMap(R) * std::sqrt(c);
  // L̇ = 2 eᵀR (f(x* + e, u* − Ke + d_u) + d_x), the disturbances along R e and B(z)ᵀ R e.
  auto push = [&](const VectorXd& e, VectorXd* d_u, VectorXd* d_x) {
    const VectorXd Re = R * e;
    const MatrixXd B = loop.plant->Jacobian(ZOf(loop, e, Constant(m, 0))).rightCols(m);
    *d_u = Along(B.transpose() * Re, s.input_per_channel, s.input_norm_d, s.input_d);
    *d_x = Along(Re, s.state_per_channel, s.state_norm_d, s.state_d);
    return 2 * Re.dot(Field(loop, e, *d_u, *d_x));
  };
  VectorXd d_u, d_x;
  const std::vector<VectorXd> best = Maximise(
      n, random, true, [&](const VectorXd& w) { return push(T * w, &d_u, &d_x); }, 2);
  for (const VectorXd& w : best) {
    VectorXd e = T * w;
    if (!ScaleInside(R, c, &e)) continue;
    if (!(push(e, &d_u, &d_x) > 0) || !Admissible(s, d_u, d_x)) continue;
    const double time = 2 / loop.rate;
    const Run coarse = Integrate(loop, R, e, d_u, d_x, time, 400);
    if (!coarse.finite || !(coarse.max > c * (1 + 1e-7))) continue;
    const Run fine = Integrate(loop, R, e, d_u, d_x, time, 800);
    if (!fine.finite || !(fine.max > c * (1 + 1e-7)) ||
        std::fabs(fine.max - coarse.max) > 1e-3 * (fine.max - c)) {
      continue;
    }
    return TrajectoryWitness{e, d_u, d_x, time, fine.max};
  }
  return std::nullopt;
}

}  // namespace stabilis::soak
