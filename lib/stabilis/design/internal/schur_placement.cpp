#include "stabilis/design/internal/schur_placement.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <optional>
#include <sstream>
#include <utility>

#include "stabilis/design/internal/uncontrollable_modes.hpp"

// LAPACKE with std::complex (see analysis/controllability.cpp).
#define lapack_complex_float std::complex<float>
#define lapack_complex_double std::complex<double>
#include <lapacke.h>

namespace stabilis::design::internal {
namespace {

using Complex = std::complex<double>;
using Eigen::Index;

// LAPACK works on copies with spare entries after them: OpenBLAS 0.3.21's AVX kernels read past
// the end of their operands (tests/hardening/openblas_zgesvd_overread.cpp), so the over-read
// must land in memory we own.
constexpr std::size_t kSlack = 512;

std::vector<double> Buffer(const Eigen::MatrixXd& M) {
  std::vector<double> buffer(static_cast<std::size_t>(M.size()) + kSlack +
                             4 * static_cast<std::size_t>(M.rows()));
  Eigen::Map<Eigen::MatrixXd>(buffer.data(), M.rows(), M.cols()) = M;
  return buffer;
}

// M = Z S Zᵀ with S in Schur canonical form (standardised 2×2 blocks), LAPACK dgees.
bool RealSchur(const Eigen::MatrixXd& M, Eigen::MatrixXd* S, Eigen::MatrixXd* Z) {
  const Index n = M.rows();
  std::vector<double> a = Buffer(M), vs = Buffer(M), wr(n + kSlack), wi(n + kSlack);
  lapack_int sdim = 0;
  const lapack_int nn = static_cast<lapack_int>(n);
  if (LAPACKE_dgees(LAPACK_COL_MAJOR, 'V', 'N', nullptr, nn, a.data(), nn, &sdim, wr.data(),
                    wi.data(), vs.data(), nn) != 0) {
    return false;
  }
  *S = Eigen::Map<Eigen::MatrixXd>(a.data(), n, n);
  *Z = Eigen::Map<Eigen::MatrixXd>(vs.data(), n, n);
  return true;
}

// Moves the diagonal block starting at row `from` to start at row `to` (0-based) by orthogonal
// swaps (LAPACK dtrexc), updating S and Z. Returns dtrexc's info (1: blocks too close to swap).
int MoveBlock(Eigen::MatrixXd* S, Eigen::MatrixXd* Z, Index from, Index to) {
  if (from == to) return 0;
  const Index n = S->rows();
  std::vector<double> t = Buffer(*S), q = Buffer(*Z);
  lapack_int ifst = static_cast<lapack_int>(from + 1), ilst = static_cast<lapack_int>(to + 1);
  const lapack_int nn = static_cast<lapack_int>(n);
  const int info =
      LAPACKE_dtrexc(LAPACK_COL_MAJOR, 'V', nn, t.data(), nn, q.data(), nn, &ifst, &ilst);
  *S = Eigen::Map<Eigen::MatrixXd>(t.data(), n, n);
  *Z = Eigen::Map<Eigen::MatrixXd>(q.data(), n, n);
  return info;
}

std::string Format(Complex z) {
  std::ostringstream out;
  out.precision(6);
  out << z.real();
  if (z.imag() != 0) out << (z.imag() > 0 ? "+" : "-") << std::abs(z.imag()) << "i";
  return out.str();
}

// The requested poles not yet given to a block.
struct Pool {
  std::vector<double> reals;
  std::vector<Complex> pairs;  // Im > 0

  double TakeReal(double near) {
    auto it = std::min_element(reals.begin(), reals.end(), [near](double a, double b) {
      return std::abs(a - near) < std::abs(b - near);
    });
    const double value = *it;
    reals.erase(it);
    return value;
  }
  Complex TakePair(Complex near) {
    auto it = std::min_element(pairs.begin(), pairs.end(), [near](Complex a, Complex b) {
      return std::abs(a - near) < std::abs(b - near);
    });
    const Complex value = *it;
    pairs.erase(it);
    return value;
  }
};

// F (m×2) with trace(S₂ + G₂F) = s and det(S₂ + G₂F) = p, the smallest in Frobenius norm among:
// single-input placements along each right singular vector v of G₂ (Ackermann: with b = G₂v,
// F = −v e₂ᵀ [b S₂b]⁻¹ φ(S₂), φ(z) = z² − s z + p) and, when G₂ has full row rank, G₂⁺(M − S₂)
// for targets M with that trace and determinant chosen close to S₂. Each candidate is checked
// on the 2×2 it produces; none passing is a failure (the block is barely reachable).
std::optional<Eigen::MatrixXd> PlaceTwoByTwo(const Eigen::Matrix2d& S2, const Eigen::MatrixXd& G2,
                                             double s, double p, double tolerance) {
  std::optional<Eigen::MatrixXd> best;
  double best_norm = std::numeric_limits<double>::infinity();
  auto consider = [&](const Eigen::MatrixXd& F) {
    if (!F.allFinite()) return;
    const Eigen::Matrix2d M = S2 + G2 * F;
    const double size = S2.norm() + (G2 * F).norm() + std::abs(s) + std::sqrt(std::abs(p));
    if (std::abs(M.trace() - s) > 1e-8 * size || std::abs(M.determinant() - p) > 1e-8 * size * size)
      return;
    if (F.norm() < best_norm) {
      best_norm = F.norm();
      best = F;
    }
  };
  const Eigen::JacobiSVD<Eigen::MatrixXd> svd(G2, Eigen::ComputeFullV);
  const Eigen::VectorXd& sigma = svd.singularValues();
  const Eigen::Matrix2d phi = S2 * S2 - s * S2 + p * Eigen::Matrix2d::Identity();
  for (Index i = 0; i < sigma.size(); ++i) {
    if (!(sigma(i) > tolerance)) continue;
    const Eigen::VectorXd v = svd.matrixV().col(i);
    const Eigen::Vector2d b = G2 * v;
    Eigen::Matrix2d C;
    C.col(0) = b;
    C.col(1) = S2 * b;
    if (!(std::abs(C.determinant()) >
          64 * std::numeric_limits<double>::epsilon() * C.col(0).norm() * C.col(1).norm()))
      continue;  // (S₂, b) uncontrollable along this input direction
    const Eigen::RowVector2d k = Eigen::RowVector2d(0.0, 1.0) * C.inverse() * phi;
    consider(-v * k);
  }
  if (sigma.size() == 2 && sigma(1) > tolerance) {
    const Eigen::CompleteOrthogonalDecomposition<Eigen::MatrixXd> cod(G2);
    const double d = 0.5 * (S2(0, 0) - S2(1, 1));
    const double xy = 0.25 * s * s - d * d - p;  // x·y so that det [s/2+d x; y s/2−d] = p
    std::vector<Eigen::Matrix2d> targets;
    auto add = [&](double m00, double m01, double m10, double m11) {
      Eigen::Matrix2d M;
      M << m00, m01, m10, m11;
      targets.push_back(M);
    };
    if (S2(0, 1) != 0) add(0.5 * s + d, S2(0, 1), xy / S2(0, 1), 0.5 * s - d);
    if (S2(1, 0) != 0) add(0.5 * s + d, xy / S2(1, 0), S2(1, 0), 0.5 * s - d);
    const double disc = 0.25 * s * s - p;
    if (disc < 0) {
      const double omega = std::sqrt(-disc);
      add(0.5 * s, omega, -omega, 0.5 * s);
    } else {
      const double root = std::sqrt(disc), l1 = 0.5 * s + root, l2 = 0.5 * s - root;
      add(l1, S2(0, 1), 0, l2);
      add(l2, S2(0, 1), 0, l1);
      add(l1, 0, S2(1, 0), l2);
      add(l2, 0, S2(1, 0), l1);
    }
    for (const Eigen::Matrix2d& M : targets) consider(cod.solve(Eigen::MatrixXd(M - S2)));
  }
  return best;
}

SchurPlacement Fail(const std::string& message) {
  SchurPlacement out;
  out.message = message;
  return out;
}

}  // namespace

SchurPlacement SchurPlacePoles(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B,
                               const std::vector<double>& real_poles,
                               const std::vector<Complex>& pair_poles, double rank_tolerance) {
  const Index m = B.cols();
  const double tolerance = rank_tolerance * std::max(A.norm(), B.norm());
  Pool pool{real_poles, pair_poles};
  SchurPlacement out;

  // Step 0: the uncontrollable modes stay and use up the requested poles nearest to them.
  const ControllableSplit split = SplitControllable(A, B, rank_tolerance);
  const Index nc = split.controllable_dimension;
  if (split.A_u.rows() > 0) {
    Eigen::EigenSolver<Eigen::MatrixXd> eig(split.A_u, /*computeEigenvectors=*/false);
    for (const Complex& mu : eig.eigenvalues()) {
      if (mu.imag() < 0) continue;
      if (mu.imag() == 0 ? pool.reals.empty() : pool.pairs.empty()) {
        return Fail("the uncontrollable mode " + Format(mu) +
                    " has no requested pole of its kind left");
      }
      if (mu.imag() == 0) {
        pool.TakeReal(mu.real());
      } else {
        pool.TakePair(mu);
      }
      ++out.kept_uncontrollable;
    }
  }
  const Eigen::MatrixXd T_c = split.T.leftCols(nc);
  const Eigen::MatrixXd A_c = T_c.transpose() * A * T_c, B_c = T_c.transpose() * B;
  Eigen::MatrixXd F = Eigen::MatrixXd::Zero(m, nc);  // A_c + B_c F has the poles

  if (nc > 0) {
    Eigen::MatrixXd S, Z;
    if (!RealSchur(A_c, &S, &Z))
      return Fail("the real Schur form of A did not converge (LAPACK dgees)");
    Eigen::MatrixXd G = Z.transpose() * B_c;
    Index top = 0;  // rows [0, top) hold assigned poles
    while (top < nc) {
      const Index last = nc - 1;
      const bool trailing_pair = last - 1 >= top && S(last, last - 1) != 0;
      Index k = 1;
      double sum = 0, product = 0;  // of the poles given to the trailing k×k window
      std::string what;             // those poles, for messages
      if (pool.reals.size() + 2 * pool.pairs.size() != static_cast<std::size_t>(nc - top)) {
        return Fail("internal: the requested poles left do not match the unassigned dimension");
      }
      if (!trailing_pair && !pool.reals.empty()) {
        const double lambda = pool.TakeReal(S(last, last));
        sum = lambda;
        what = Format(lambda);
      } else {
        k = 2;
        if (!trailing_pair) {
          // A lone real eigenvalue must take a pair: bring the nearest other real eigenvalue
          // (one exists: the unassigned dimension is even when only pairs are left) next to it.
          Index other = -1;
          for (Index i = top; i < last;) {
            const bool block2 = i + 1 < last && S(i + 1, i) != 0;
            if (!block2) other = i;
            i += block2 ? 2 : 1;
          }
          if (other < 0)
            return Fail("internal: no second real eigenvalue to pair with " +
                        Format(S(last, last)));
          if (MoveBlock(&S, &Z, other, last - 1) != 0) {
            return Fail("the Schur reordering could not bring the eigenvalue " +
                        Format(S(other, other)) + " next to " + Format(S(last, last)) +
                        " (LAPACK dtrexc: blocks too close to swap)");
          }
          G = Z.transpose() * B_c;
        }
        const Complex mu =
            trailing_pair
                ? Complex(S(last, last), std::sqrt(std::abs(S(last - 1, last) * S(last, last - 1))))
                : Complex(0.5 * (S(last - 1, last - 1) + S(last, last)), 0.0);
        if (!pool.pairs.empty()) {
          const Complex lambda = pool.TakePair(mu);
          sum = 2 * lambda.real();
          product = std::norm(lambda);
          what = Format(lambda) + ", " + Format(std::conj(lambda));
        } else {
          if (pool.reals.size() < 2)
            return Fail("internal: two real poles expected for a 2x2 block");
          const double l1 = pool.TakeReal(mu.real()), l2 = pool.TakeReal(mu.real());
          sum = l1 + l2;
          product = l1 * l2;
          what = Format(l1) + ", " + Format(l2);
        }
      }
      const Index w = nc - k;  // first row of the trailing window
      const Eigen::MatrixXd G2 = G.middleRows(w, k);
      if (!(G2.norm() > tolerance)) {
        return Fail(
            "the trailing Schur block is not reached by B (numerically uncontrollable, ‖G₂‖ = " +
            Format(G2.norm()) + ") while placing " + what);
      }
      Eigen::MatrixXd F2;
      if (k == 1) {
        F2 = G2.transpose() * ((sum - S(w, w)) / G2.squaredNorm());
      } else {
        const std::optional<Eigen::MatrixXd> f =
            PlaceTwoByTwo(S.block<2, 2>(w, w), G2, sum, product, tolerance);
        if (!f)
          return Fail("no 2x2 feedback places " + what + " on a barely reachable trailing block");
        F2 = *f;
      }
      // The update touches the trailing columns only: S stays block upper triangular.
      S.middleCols(w, k) += G * F2;
      F += F2 * Z.middleCols(w, k).transpose();
      ++out.updates;
      if (k == 2) {  // standardise the new 2×2 (or split it into two 1×1 blocks)
        Eigen::MatrixXd S2, Q2;
        if (!RealSchur(S.block(w, w, 2, 2), &S2, &Q2))
          return Fail("LAPACK dgees failed on a 2x2 block");
        S.block(0, w, w, 2) = S.block(0, w, w, 2) * Q2;
        S.block(w, w, 2, 2) = S2;
        Z.middleCols(w, 2) = Z.middleCols(w, 2) * Q2;
      }
      // Move the assigned block(s) to the top of the unassigned part.
      for (Index row = w; row < nc;) {
        const Index size = row + 1 < nc && S(row + 1, row) != 0 ? 2 : 1;
        if (MoveBlock(&S, &Z, row, top) != 0) {
          return Fail("the Schur reordering could not move the placed pole(s) " + what +
                      " past the open-loop eigenvalues (LAPACK dtrexc: blocks too close to swap)");
        }
        top += size;
        row += size;
      }
      G = Z.transpose() * B_c;
    }
  }
  out.K = -F * T_c.transpose();
  out.success = out.K.allFinite();
  std::ostringstream msg;
  msg << "Schur method (Varga 1981, SLICOT SB01BD): " << out.updates << " update"
      << (out.updates == 1 ? "" : "s");
  if (out.kept_uncontrollable > 0)
    msg << ", " << out.kept_uncontrollable << " uncontrollable mode(s) kept";
  out.message = out.success ? msg.str() : "the Schur method produced a non-finite gain";
  if (!out.success) out.K.resize(0, 0);
  return out;
}

}  // namespace stabilis::design::internal
