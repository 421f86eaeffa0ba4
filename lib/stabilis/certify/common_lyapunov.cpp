#include "stabilis/certify/common_lyapunov.hpp"

#include <cblas.h>
#include <dsdp5.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <mutex>
#include <random>
#include <span>

#include "stabilis/certify/interval_eval.hpp"
#include "stabilis/model/error.hpp"

namespace stabilis::certify {
// The helpers in a namespace of their own: the unity build compiles this file with the other
// certify sources, whose anonymous namespaces have helpers of the same names.
namespace sdp {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

// DSDP keeps global state (its output file and log switches): one program at a time.
std::mutex& DsdpMutex() {
  static std::mutex mutex;
  return mutex;
}

// One OpenBLAS thread while it lives. DSDP's answer depends on the BLAS thread count: OpenBLAS's
// threaded kernels round differently, the program's optimum is not unique to more than ~1e-7, and
// the region's bisection downstream turns that into other digits of a certified level (the
// cart-pole's shape search: κ(R) 144.65830 with two threads, 144.65826 with one, and c 0.1378066
// against 0.1378034). The programs are small (n × n blocks), so one thread costs nothing, and the
// same spec gives the same design on every machine. Lowering the count creates no thread, and
// restoring it recreates none (OpenBLAS keeps its pool); other threads' BLAS calls meanwhile run
// on one thread, which only slows them.
class OneBlasThread {
 public:
  OneBlasThread() : previous_(openblas_get_num_threads()) {
    if (previous_ > 1) openblas_set_num_threads(1);
  }
  ~OneBlasThread() {
    if (previous_ > 1) openblas_set_num_threads(previous_);
  }
  OneBlasThread(const OneBlasThread&) = delete;
  OneBlasThread& operator=(const OneBlasThread&) = delete;

 private:
  int previous_;
};

// Packed lower triangle, DSDP's format: entry (i, j), i ≥ j, at i(i+1)/2 + j.
std::vector<double> Packed(const Eigen::MatrixXd& M) {
  const int n = static_cast<int>(M.rows());
  std::vector<double> v(static_cast<std::size_t>(n * (n + 1) / 2));
  for (int i = 0; i < n; ++i)
    for (int j = 0; j <= i; ++j)
      v[static_cast<std::size_t>(i * (i + 1) / 2 + j)] = 0.5 * (M(i, j) + M(j, i));
  return v;
}

// E_ij, the symmetric basis of R: R = Σ_{i≥j} r_ij E_ij with R(i, j) = R(j, i) = r_ij.
Eigen::MatrixXd Basis(int n, int i, int j) {
  Eigen::MatrixXd E = Eigen::MatrixXd::Zero(n, n);
  E(i, j) = 1;
  E(j, i) = 1;
  return E;
}

// One dual-form program max bᵀy s.t. C_b − Σ_i y_i A_{b,i} ⪰ 0 for every block b, with y's first
// n(n+1)/2 entries R's lower triangle and one more variable (t or γ). DSDP holds pointers into
// `data`, so it lives as long as the solve.
class LmiProgram {
 public:
  explicit LmiProgram(int n) : n_(n), vars_(n * (n + 1) / 2 + 1) {}

  // A block: C and the matrices of the R-variables (by basis index) and of the last variable.
  void AddBlock(const Eigen::MatrixXd& C, const std::vector<Eigen::MatrixXd>& of_r,
                const Eigen::MatrixXd& of_last) {
    blocks_.push_back({Packed(C), {}, Packed(of_last)});
    for (const Eigen::MatrixXd& A : of_r) blocks_.back().of_r.push_back(Packed(A));
  }

  // maximise `sign`·(the last variable). Returns R and the last variable's value.
  LyapunovLmiSolution Solve(double sign) {
    const std::lock_guard<std::mutex> lock(DsdpMutex());
    const OneBlasThread one_thread;
    LyapunovLmiSolution out;
    DSDP dsdp = nullptr;
    SDPCone cone = nullptr;
    const int packed = n_ * (n_ + 1) / 2;
    bool ok = DSDPCreate(vars_, &dsdp) == 0 &&
              DSDPCreateSDPCone(dsdp, static_cast<int>(blocks_.size()), &cone) == 0;
    for (std::size_t b = 0; ok && b < blocks_.size(); ++b) {
      Block& block = blocks_[b];
      const int bi = static_cast<int>(b);
      ok = SDPConeSetBlockSize(cone, bi, n_) == 0 &&
           SDPConeSetADenseVecMat(cone, bi, 0, n_, 1.0, block.C.data(), packed) == 0;
      for (int v = 0; ok && v < vars_ - 1; ++v) {
        ok = SDPConeSetADenseVecMat(cone, bi, v + 1, n_, 1.0,
                                    block.of_r[static_cast<std::size_t>(v)].data(), packed) == 0;
      }
      if (ok)
        ok = SDPConeSetADenseVecMat(cone, bi, vars_, n_, 1.0, block.of_last.data(), packed) == 0;
    }
    for (int v = 1; ok && v < vars_; ++v) ok = DSDPSetDualObjective(dsdp, v, 0.0) == 0;
    if (ok) ok = DSDPSetDualObjective(dsdp, vars_, sign) == 0;
    if (ok) {
      DSDPSetStandardMonitor(dsdp, 0);
      DSDPSetGapTolerance(dsdp, 1e-6);
      DSDPSetMaxIts(dsdp, 300);
      ok = DSDPSetup(dsdp) == 0 && DSDPSolve(dsdp) == 0;
    }
    DSDPTerminationReason reason = CONTINUE_ITERATING;
    DSDPSolutionType type = DSDP_PDUNKNOWN;
    if (ok) {
      DSDPStopReason(dsdp, &reason);
      DSDPGetSolutionType(dsdp, &type);
      DSDPGetIts(dsdp, &out.iterations);
      std::vector<double> y(static_cast<std::size_t>(vars_));
      DSDPGetY(dsdp, y.data(), vars_);
      out.R.resize(n_, n_);
      int k = 0;
      for (int i = 0; i < n_; ++i)
        for (int j = 0; j <= i; ++j) out.R(i, j) = out.R(j, i) = y[static_cast<std::size_t>(k++)];
      out.objective = y.back();
      out.solved = (reason == DSDP_CONVERGED || reason == DSDP_UPPERBOUND ||
                    reason == DSDP_MAX_IT || reason == DSDP_SMALL_STEPS) &&
                   type != DSDP_INFEASIBLE && out.R.allFinite() && std::isfinite(out.objective);
    }
    out.status = !ok ? "DSDP rejected the program"
                     : "DSDP stop reason " + std::to_string(static_cast<int>(reason)) +
                           ", solution type " + std::to_string(static_cast<int>(type)) + ", " +
                           std::to_string(out.iterations) + " iterations";
    if (dsdp) DSDPDestroy(dsdp);
    return out;
  }

  int n() const { return n_; }

 private:
  struct Block {
    std::vector<double> C;
    std::vector<std::vector<double>> of_r;
    std::vector<double> of_last;
  };
  int n_ = 0, vars_ = 0;
  std::vector<Block> blocks_;
};

// The basis E_ij in y's order (i ≥ j, row by row).
std::vector<Eigen::MatrixXd> RBasis(int n) {
  std::vector<Eigen::MatrixXd> basis;
  for (int i = 0; i < n; ++i)
    for (int j = 0; j <= i; ++j) basis.push_back(Basis(n, i, j));
  return basis;
}

void CheckSizes(const char* fn, const std::vector<Eigen::MatrixXd>& A) {
  if (A.empty()) throw PreconditionError(std::string(fn) + ": no matrices");
  for (const Eigen::MatrixXd& a : A) {
    if (a.rows() != A[0].rows() || a.cols() != a.rows() || a.rows() == 0 || !a.allFinite()) {
      throw PreconditionError(std::string(fn) +
                              ": the matrices must be finite, square and of one size");
    }
  }
}

// −(AᵀE + EA + shift·E) for each basis matrix E, scaled by `scale`.
std::vector<Eigen::MatrixXd> LyapunovImages(const Eigen::MatrixXd& A, double shift, double scale,
                                            const std::vector<Eigen::MatrixXd>& basis) {
  // C − Σ r_ij A_ij = −(AᵀR + RA + sR)·scale with C = 0 ⟺ A_ij = (AᵀE_ij + E_ijA + sE_ij)·scale.
  std::vector<Eigen::MatrixXd> images;
  for (const Eigen::MatrixXd& E : basis)
    images.push_back(scale * (A.transpose() * E + E * A + shift * E));
  return images;
}

double Abscissa(const Eigen::MatrixXd& A) {
  return Eigen::EigenSolver<Eigen::MatrixXd>(A, false).eigenvalues().real().maxCoeff();
}

double Seconds(std::chrono::steady_clock::time_point since) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - since).count();
}

std::string Vector(const Eigen::VectorXd& p) {
  std::string s;
  for (Eigen::Index k = 0; k < p.size(); ++k) {
    char text[32];
    std::snprintf(text, sizeof text, "%.6g", p(k));
    s += (k ? ", " : "") + std::string(text);
  }
  return s;
}

std::string Number(double v) {
  char text[32];
  std::snprintf(text, sizeof text, "%.4g", v);
  return text;
}

}  // namespace
}  // namespace sdp

namespace sdp {
namespace {

// The two programs share R − I ⪰ 0 and the scaled Lyapunov blocks; they differ in the last
// variable: kSlack: t in −(AᵀR + RA + sR)/‖·‖ ⪰ tI with cap·I − R ⪰ 0; kCondition: γ in γI − R ⪰ 0.
enum class LastVariable { kSlack, kCondition };
LmiProgram LyapunovProgram(const std::vector<Eigen::MatrixXd>& A, double shift, LastVariable last,
                           double cap) {
  const int n = static_cast<int>(A[0].rows());
  const std::vector<Eigen::MatrixXd> basis = RBasis(n);
  const Eigen::MatrixXd I = Eigen::MatrixXd::Identity(n, n), Z = Eigen::MatrixXd::Zero(n, n);
  const bool slack = last == LastVariable::kSlack;
  LmiProgram program(n);
  std::vector<Eigen::MatrixXd> minus_basis;
  for (const Eigen::MatrixXd& E : basis) minus_basis.push_back(-E);
  program.AddBlock(-I, minus_basis, Z);  // R − I ⪰ 0
  program.AddBlock(slack ? Eigen::MatrixXd(cap * I) : Z, basis,
                   slack ? Z : Eigen::MatrixXd(-I));  // cap·I or γI − R ⪰ 0
  for (const Eigen::MatrixXd& a : A) {  // −(AᵀR + RA + sR)/‖A + s/2‖ (− tI) ⪰ 0
    const double scale = 1.0 / std::max((a + 0.5 * shift * I).norm(), 1e-300);
    program.AddBlock(Z, LyapunovImages(a, shift, scale, basis), slack ? I : Z);
  }
  return program;
}

}  // namespace
}  // namespace sdp

LyapunovLmiSolution MaximiseLyapunovSlack(const std::vector<Eigen::MatrixXd>& A, double shift,
                                          double cap) {
  sdp::CheckSizes("MaximiseLyapunovSlack", A);
  if (!(cap > 1) || !std::isfinite(shift))
    throw PreconditionError("MaximiseLyapunovSlack: cap must be > 1");
  return sdp::LyapunovProgram(A, shift, sdp::LastVariable::kSlack, cap).Solve(1.0);
}

LyapunovLmiSolution MinimiseLyapunovCondition(const std::vector<Eigen::MatrixXd>& A, double shift) {
  sdp::CheckSizes("MinimiseLyapunovCondition", A);
  return sdp::LyapunovProgram(A, shift, sdp::LastVariable::kCondition, 0.0).Solve(-1.0);
}

bool CommonLyapunovOptions::IsValid(std::string* error) const {
  std::string problem;
  if (max_vertices < 1)
    problem = "max_vertices must be >= 1";
  else if (!(max_condition > 1) || !std::isfinite(max_condition))
    problem = "max_condition must be finite and > 1";
  else if (bisection_steps < 1)
    problem = "bisection_steps must be >= 1";
  else if (!(decay_fraction > 0 && decay_fraction < 1))
    problem = "decay_fraction must be in (0, 1)";
  else if (cutting_rounds < 0)
    problem = "cutting_rounds must be >= 0";
  else if (!linear.IsValid(&problem)) {
  }
  if (problem.empty()) return true;
  if (error) *error = "CommonLyapunovOptions: " + problem;
  return false;
}

CommonLyapunovResult SearchCommonLyapunov(const ClosedLoopModel& model, double psi,
                                          const CommonLyapunovOptions& options) {
  std::string error;
  if (!options.IsValid(&error)) throw PreconditionError("SearchCommonLyapunov: " + error);
  if (!model.robust())
    throw PreconditionError("SearchCommonLyapunov: the model has no parameter box");
  if (!(psi > 0)) throw PreconditionError("SearchCommonLyapunov: psi must be > 0");
  const ParameterBox& box = model.parameters;
  CommonLyapunovResult out;
  out.psi = psi;
  out.record.psi_requested = psi;

  // The samples: the nominal point and the vertices; with more vertices than max_vertices, each
  // parameter's two ends with the others nominal and a seeded draw of max_vertices vertices (the
  // proof decides, and the points where it finds λ_min smallest join the next round).
  std::vector<int> spans;
  for (int q = 0; q < box.size(); ++q)
    if (box.upper(q) > box.lower(q)) spans.push_back(q);
  std::vector<Eigen::VectorXd> samples{box.nominal};
  const auto vertex = [&](unsigned long long bits) {
    Eigen::VectorXd p = box.lower;
    for (std::size_t b = 0; b < spans.size(); ++b)
      if ((bits >> b) & 1ULL) p(spans[b]) = box.upper(spans[b]);
    return p;
  };
  if (spans.size() < 63 &&
      (1ULL << spans.size()) <= static_cast<unsigned long long>(options.max_vertices)) {
    for (unsigned long long bits = 0; bits < (1ULL << spans.size()); ++bits)
      samples.push_back(vertex(bits));
  } else {
    for (int q : spans) {
      for (double end : {box.lower(q), box.upper(q)}) {
        samples.push_back(box.nominal);
        samples.back()(q) = end;
      }
    }
    std::mt19937_64 draw(23);
    for (int k = 0; k < options.max_vertices; ++k) samples.push_back(vertex(draw()));
  }

  double sdp_seconds = 0, proof_seconds = 0;
  std::vector<Eigen::MatrixXd> A = ClosedLoopMatricesAt(model, samples);  // A_C at each sample
  // A round only adds samples, so a shift infeasible in one round stays so in the next, and the
  // last round's feasible shift, when it still is, is within the bisection's resolution of s_max.
  double previous_lo = 0.0, previous_hi = sdp::kInf;
  for (int round = 0;; ++round) {
    out.record.samples = static_cast<int>(samples.size());
    out.record.rounds = round;
    // No R exists for a shift at or beyond −2α(A_v) at any sample.
    double cap = sdp::kInf;
    Eigen::Index worst_sample = 0;
    for (std::size_t v = 0; v < A.size(); ++v) {
      const double limit = -2.0 * sdp::Abscissa(A[v]);
      if (limit < cap) {
        cap = limit;
        worst_sample = static_cast<Eigen::Index>(v);
      }
    }
    const auto started = std::chrono::steady_clock::now();
    const auto feasible = [&](double shift) {
      ++out.record.solves;
      const LyapunovLmiSolution s = MaximiseLyapunovSlack(A, shift, options.max_condition);
      return s.solved && s.objective > 1e-9;
    };
    double lo = 0.0, hi = std::min(cap, previous_hi);  // feasible below lo (0: not yet known), infeasible at hi
    if (!(cap > 0)) {
      out.message =
          "A_C(p) at p = (" + sdp::Vector(samples[static_cast<std::size_t>(worst_sample)]) +
          ") is not stable (spectral abscissa " + sdp::Number(-cap / 2) + "): no R exists";
      break;
    }
    if (cap <= psi && !options.psi_free) {
      out.message = "A_C(p) at p = (" +
                    sdp::Vector(samples[static_cast<std::size_t>(worst_sample)]) +
                    ") has spectral abscissa " + sdp::Number(-cap / 2) +
                    " >= -psi/2: no R exists for psi = " + sdp::Number(psi) + " (psi < " +
                    sdp::Number(cap) + " is needed)";
      break;
    }
    if (previous_lo > 0 && previous_lo < hi && feasible(previous_lo)) {
      lo = previous_lo;  // still feasible: s_max is in [lo, hi], as narrow as the last bisection left it
    } else if (!feasible(std::numeric_limits<double>::min())) {
      sdp_seconds += sdp::Seconds(started);
      out.message = "the semidefinite program finds no common R with condition number <= " +
                    sdp::Number(options.max_condition) + " for the " +
                    std::to_string(samples.size()) + " sample points of the box, at any shift";
      break;
    }
    if (lo == 0.0) {
      if (previous_lo > 0 && previous_lo < hi) hi = previous_lo;  // refuted just above
      for (int step = 0; step < options.bisection_steps; ++step) {
        const double mid = lo > 0 ? 0.5 * (lo + hi) : 0.5 * hi;
        (feasible(mid) ? lo : hi) = mid;
      }
    }
    if (!(lo > 0)) lo = std::numeric_limits<double>::min();
    previous_lo = lo;
    previous_hi = hi;
    out.record.shift_max = lo;
    double use_psi = psi, beta = options.decay_fraction * (lo - psi);
    if (options.psi_free) {
      // ψ and the decay β enter the region's test η(c) < φc and the ultimate level η/φ as the
      // product ψβ (η ∝ 1/ψ, φ ≥ β): for ψ + β ≤ s_max it is largest at ψ = β, here 0.9·s_max/2
      // (a tenth kept from the edge of feasibility, as decay_fraction keeps half for a given ψ).
      use_psi = beta = 0.45 * lo;
      out.record.psi_changed = use_psi != psi;
    } else if (lo <= psi) {
      sdp_seconds += sdp::Seconds(started);
      out.message = "the semidefinite program finds a common R for the " +
                    std::to_string(samples.size()) +
                    " sample points of the box only for psi + decay < " + sdp::Number(lo) +
                    " (psi = " + sdp::Number(psi) + "; give certificate.psi below it)";
      break;
    }
    out.record.beta = beta;
    ++out.record.solves;
    LyapunovLmiSolution best = MinimiseLyapunovCondition(A, use_psi + beta);
    if (!best.solved || Eigen::LLT<Eigen::MatrixXd>(best.R).info() != Eigen::Success) {
      ++out.record.solves;
      best = MaximiseLyapunovSlack(A, use_psi + beta, options.max_condition);
    }
    sdp_seconds += sdp::Seconds(started);
    if (!best.solved || Eigen::LLT<Eigen::MatrixXd>(best.R).info() != Eigen::Success) {
      out.message =
          "the semidefinite program did not return a positive definite R (" + best.status + ")";
      break;
    }
    const Eigen::VectorXd eig =
        Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(best.R).eigenvalues();
    out.R = best.R / eig(0);  // λ_min(R) = 1
    out.record.condition = eig(eig.size() - 1) / eig(0);
    out.psi = use_psi;
    const auto proving = std::chrono::steady_clock::now();
    out.linear = BoundRobustLinear(model, out.R, use_psi, box, options.linear);
    proof_seconds += sdp::Seconds(proving);
    if (out.linear.bounded && out.linear.phi_lower > 0) {
      out.found = true;
      out.message.clear();
      break;
    }
    out.message = "the common R of the semidefinite program (" + std::to_string(samples.size()) +
                  " sample points) was not proven over the box: lambda_min(S'(p), R) >= " +
                  sdp::Number(out.linear.phi_lower) + ", smallest value found " +
                  sdp::Number(out.linear.phi_upper) + " at p = (" +
                  sdp::Vector(out.linear.worst_point) + ")";
    if (round >= options.cutting_rounds) break;
    std::vector<Eigen::VectorXd> added{out.linear.worst_point};
    if (out.linear.tightest_lower.size() == box.size()) {
      added.push_back(0.5 * (out.linear.tightest_lower + out.linear.tightest_upper));
    }
    for (Eigen::MatrixXd& a : ClosedLoopMatricesAt(model, added)) A.push_back(std::move(a));
    samples.insert(samples.end(), added.begin(), added.end());
  }
  out.record.sdp_seconds = sdp_seconds;
  out.record.proof_seconds = proof_seconds;
  return out;
}

}  // namespace stabilis::certify
