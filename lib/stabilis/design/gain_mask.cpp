#include "stabilis/design/gain_mask.hpp"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <deque>
#include <limits>
#include <sstream>

#include "stabilis/design/internal/min_cost_assignment.hpp"
#include "stabilis/model/error.hpp"

namespace stabilis::design {

namespace {

[[noreturn]] void Fail(const std::string& function, const std::string& message) {
  throw InputError(SourcePosition{}, function + ": " + message);
}

// Structural non-zero pattern: |M(i,j)| > tol · max|M|.
Eigen::Matrix<bool, Eigen::Dynamic, Eigen::Dynamic> Pattern(const Eigen::MatrixXd& M, double tol) {
  const double scale = M.size() > 0 ? M.cwiseAbs().maxCoeff() : 0.0;
  Eigen::Matrix<bool, Eigen::Dynamic, Eigen::Dynamic> p(M.rows(), M.cols());
  for (Eigen::Index i = 0; i < M.rows(); ++i)
    for (Eigen::Index j = 0; j < M.cols(); ++j) p(i, j) = scale > 0 && std::abs(M(i, j)) > tol * scale;
  return p;
}

}  // namespace

GainMask FullMask(int m, int n) {
  if (m < 1 || n < 1) Fail("FullMask", "expected m, n >= 1, got m = " + std::to_string(m) + ", n = " + std::to_string(n));
  return GainMask::Constant(m, n, true);
}

GainMask MaskFromLists(int m, int n, const std::vector<std::vector<int>>& states_per_input) {
  if (m < 1 || n < 1) Fail("MaskFromLists", "expected m, n >= 1, got m = " + std::to_string(m) + ", n = " + std::to_string(n));
  if (static_cast<int>(states_per_input.size()) != m)
    Fail("MaskFromLists", "expected one state list per input (" + std::to_string(m) + "), got " +
                              std::to_string(states_per_input.size()));
  GainMask mask = GainMask::Constant(m, n, false);
  for (int i = 0; i < m; ++i) {
    for (int j : states_per_input[i]) {
      if (j < 0 || j >= n)
        Fail("MaskFromLists", "input u" + std::to_string(i + 1) + " feeds back state index " + std::to_string(j) +
                                  ", expected 0 <= index < " + std::to_string(n));
      if (mask(i, j))
        Fail("MaskFromLists", "input u" + std::to_string(i + 1) + " lists state x" + std::to_string(j + 1) + " twice");
      mask(i, j) = true;
    }
  }
  return mask;
}

std::vector<std::pair<int, int>> FreeEntries(const GainMask& mask) {
  std::vector<std::pair<int, int>> entries;
  for (Eigen::Index i = 0; i < mask.rows(); ++i)
    for (Eigen::Index j = 0; j < mask.cols(); ++j)
      if (mask(i, j)) entries.emplace_back(static_cast<int>(i), static_cast<int>(j));
  return entries;
}

int FreeEntryCount(const GainMask& mask) { return static_cast<int>(mask.count()); }

Eigen::VectorXd PackFree(const Eigen::MatrixXd& K, const GainMask& mask) {
  assert(K.rows() == mask.rows() && K.cols() == mask.cols());
  const auto entries = FreeEntries(mask);
  Eigen::VectorXd x(static_cast<Eigen::Index>(entries.size()));
  for (std::size_t k = 0; k < entries.size(); ++k) x(static_cast<Eigen::Index>(k)) = K(entries[k].first, entries[k].second);
  return x;
}

Eigen::MatrixXd UnpackFree(const Eigen::VectorXd& x, const GainMask& mask) {
  const auto entries = FreeEntries(mask);
  assert(x.size() == static_cast<Eigen::Index>(entries.size()));
  Eigen::MatrixXd K = Eigen::MatrixXd::Zero(mask.rows(), mask.cols());
  for (std::size_t k = 0; k < entries.size(); ++k) K(entries[k].first, entries[k].second) = x(static_cast<Eigen::Index>(k));
  return K;
}

bool RespectsMask(const Eigen::MatrixXd& K, const GainMask& mask) {
  if (K.rows() != mask.rows() || K.cols() != mask.cols()) return false;
  for (Eigen::Index i = 0; i < K.rows(); ++i)
    for (Eigen::Index j = 0; j < K.cols(); ++j)
      if (!mask(i, j) && K(i, j) != 0.0) return false;
  return true;
}

namespace {

std::string MaskName(const std::vector<std::string>& names, Eigen::Index k, const char* prefix) {
  if (k >= 0 && k < static_cast<Eigen::Index>(names.size())) return names[static_cast<std::size_t>(k)];
  return prefix + std::to_string(k + 1);
}

}  // namespace

std::string MaskToText(const GainMask& mask, const std::vector<std::string>& state_names,
                       const std::vector<std::string>& input_names) {
  std::string out;
  for (Eigen::Index i = 0; i < mask.rows(); ++i) {
    std::vector<std::string> states;
    for (Eigen::Index j = 0; j < mask.cols(); ++j) {
      if (mask(i, j)) states.push_back(MaskName(state_names, j, "x"));
    }
    std::string fed = states.empty() ? "nothing" : "";
    for (std::size_t k = 0; k < states.size(); ++k) {
      fed += (k == 0 ? "" : k + 1 == states.size() ? " and " : ", ") + states[k];
    }
    out += (i == 0 ? "" : "; ") + MaskName(input_names, i, "u") + " feeds back " + fed;
  }
  return out;
}

std::string MaskToString(const GainMask& mask) {
  std::ostringstream out;
  for (Eigen::Index i = 0; i < mask.rows(); ++i) {
    if (i > 0) out << "; ";
    out << "u" << i + 1 << " <- ";
    bool any = false;
    for (Eigen::Index j = 0; j < mask.cols(); ++j) {
      if (!mask(i, j)) continue;
      out << (any ? "," : "") << "x" << j + 1;
      any = true;
    }
    if (!any) out << "(none)";
  }
  return out.str();
}

AutoMaskResult DeriveAutoMask(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B, double relative_zero_tolerance,
                              const std::vector<std::string>& state_names,
                              const std::vector<std::string>& input_names) {
  auto x = [&](int i) { return MaskName(state_names, i, "x"); };
  auto u = [&](int j) { return MaskName(input_names, j, "u"); };
  if (A.rows() != A.cols() || A.rows() < 1)
    Fail("DeriveAutoMask", "expected a square non-empty A, got " + std::to_string(A.rows()) + "x" + std::to_string(A.cols()));
  if (B.rows() != A.rows() || B.cols() < 1)
    Fail("DeriveAutoMask", "expected B with " + std::to_string(A.rows()) + " rows and >= 1 column, got " +
                               std::to_string(B.rows()) + "x" + std::to_string(B.cols()));
  if (!(relative_zero_tolerance >= 0.0 && relative_zero_tolerance < 1.0))
    Fail("DeriveAutoMask", "expected 0 <= relative_zero_tolerance < 1, got " + std::to_string(relative_zero_tolerance));
  const int n = static_cast<int>(A.rows());
  const int m = static_cast<int>(B.cols());
  const auto a_nz = Pattern(A, relative_zero_tolerance);
  const auto b_nz = Pattern(B, relative_zero_tolerance);

  AutoMaskResult result;
  result.mask = GainMask::Constant(m, n, false);
  result.matched_state.assign(m, -1);

  // Step 1: weighted maximum-cardinality matching input ↔ state. A non-edge costs `kNoEdge`,
  // larger than any sum of real edge costs, so cardinality is maximised first.
  const double kNoEdge = 1e6;
  Eigen::MatrixXd cost(m, n);  // input × state
  for (int j = 0; j < m; ++j) {
    const double col_max = B.col(j).cwiseAbs().maxCoeff();
    for (int i = 0; i < n; ++i)
      cost(j, i) = b_nz(i, j) ? -std::log(std::abs(B(i, j)) / col_max) : kNoEdge;
  }
  auto solve = [&](const Eigen::MatrixXd& c) {
    // Returns per input the matched state or -1 (non-edges dropped).
    std::vector<int> match(m, -1);
    if (m <= n) {
      const auto sigma = internal::MinCostAssignment(c);
      for (int j = 0; j < m; ++j)
        if (!sigma.empty() && c(j, sigma[j]) < kNoEdge) match[j] = sigma[j];
    } else {
      const Eigen::MatrixXd ct = c.transpose();
      const auto sigma = internal::MinCostAssignment(ct);
      for (int i = 0; i < n; ++i)
        if (!sigma.empty() && ct(i, sigma[i]) < kNoEdge) match[sigma[i]] = i;
    }
    return match;
  };
  result.matched_state = solve(cost);
  const int cardinality = static_cast<int>(std::count_if(result.matched_state.begin(), result.matched_state.end(),
                                                         [](int s) { return s >= 0; }));
  // Another maximum matching exists iff forbidding one matched edge keeps the cardinality.
  std::string alternative;
  for (int j = 0; j < m && alternative.empty(); ++j) {
    if (result.matched_state[j] < 0) continue;
    Eigen::MatrixXd c = cost;
    c(j, result.matched_state[j]) = kNoEdge;
    const auto other = solve(c);
    const int card = static_cast<int>(std::count_if(other.begin(), other.end(), [](int s) { return s >= 0; }));
    if (card == cardinality) {
      std::ostringstream text;
      for (int k = 0; k < m; ++k)
        if (other[k] >= 0) text << (text.tellp() > 0 ? ", " : "") << u(k) << " with " << x(other[k]);
      alternative = text.str();
    }
  }
  if (!alternative.empty()) result.ambiguous = true;

  // Step 2: shortest paths from each input through unpaired states.
  std::vector<int> owner(n, -1);
  for (int j = 0; j < m; ++j)
    if (result.matched_state[j] >= 0) owner[result.matched_state[j]] = j;
  const int kInf = std::numeric_limits<int>::max();
  std::vector<std::vector<int>> dist(m, std::vector<int>(n, kInf));
  for (int j = 0; j < m; ++j) {
    std::deque<int> queue;
    if (result.matched_state[j] >= 0) {
      dist[j][result.matched_state[j]] = 0;
      queue.push_back(result.matched_state[j]);
    }
    // Direct actuation of unpaired states: length 1 (processed after the length-0 source, and
    // BFS order keeps lengths non-decreasing because the deque holds lengths 0 then 1).
    for (int i = 0; i < n; ++i)
      if (b_nz(i, j) && owner[i] < 0 && dist[j][i] == kInf) {
        dist[j][i] = 1;
        queue.push_back(i);
      }
    while (!queue.empty()) {
      const int k = queue.front();
      queue.pop_front();
      for (int i = 0; i < n; ++i) {
        if (i == k || !a_nz(i, k) || owner[i] >= 0 || dist[j][i] != kInf) continue;
        dist[j][i] = dist[j][k] + 1;
        queue.push_back(i);
      }
    }
  }
  std::vector<std::string> ties;
  for (int i = 0; i < n; ++i) {
    if (owner[i] >= 0) {
      result.mask(owner[i], i) = true;
      continue;
    }
    int best = kInf;
    for (int j = 0; j < m; ++j) best = std::min(best, dist[j][i]);
    if (best == kInf) {
      result.unassigned.push_back(i);
      continue;
    }
    int tied = 0;
    for (int j = 0; j < m; ++j)
      if (dist[j][i] == best) {
        result.mask(j, i) = true;
        ++tied;
      }
    if (tied > 1) {
      result.ambiguous = true;
      ties.push_back(x(i));
    }
  }

  std::ostringstream text;
  text << "auto mask: inputs paired with the states they actuate (maximum matching on B != 0, "
          "ties broken by |B(i,j)|/max|B(:,j)|), then each other state given to the input nearest "
          "along integrator chains (A(i,k) != 0: x_k drives x_i). Pairing:";
  for (int j = 0; j < m; ++j)
    text << (j == 0 ? " " : ", ") << u(j) << " with " << (result.matched_state[j] >= 0 ? x(result.matched_state[j]) : "(none)");
  text << ". Structure: " << MaskToText(result.mask, state_names, input_names) << ".";
  if (!alternative.empty()) text << " Ambiguous: another pairing with as many inputs exists (" << alternative << ").";
  if (!ties.empty()) {
    text << " Ambiguous: equally near to several inputs, fed back by each:";
    for (const auto& t : ties) text << " " << t;
    text << ".";
  }
  if (!result.unassigned.empty()) {
    text << " Not reached by any input (not fed back):";
    for (int i : result.unassigned) text << " " << x(i);
    text << ".";
  }
  result.explanation = text.str();
  return result;
}

GainMask AutoMask(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B, std::string* rule_explanation,
                  const std::vector<std::string>& state_names, const std::vector<std::string>& input_names) {
  AutoMaskResult result = DeriveAutoMask(A, B, 1e-12, state_names, input_names);
  if (rule_explanation != nullptr) *rule_explanation = result.explanation;
  return result.mask;
}

void CheckStructuredProblem(const std::string& function, const Eigen::MatrixXd& A, const Eigen::MatrixXd& B,
                            const GainMask& mask) {
  auto fail = [&](const std::string& message) { throw InputError(SourcePosition{}, function + ": " + message); };
  const Eigen::Index n = A.rows();
  if (n < 1 || A.cols() != n) {
    fail("expected a square non-empty A, got " + std::to_string(A.rows()) + "x" + std::to_string(A.cols()));
  }
  if (B.rows() != n || B.cols() < 1) {
    fail("expected B with " + std::to_string(n) + " rows, got " + std::to_string(B.rows()) + "x" +
         std::to_string(B.cols()));
  }
  const Eigen::Index m = B.cols();
  if (mask.rows() != m || mask.cols() != n) {
    fail("expected a " + std::to_string(m) + "x" + std::to_string(n) + " mask, got " + std::to_string(mask.rows()) +
         "x" + std::to_string(mask.cols()));
  }
  if (!A.allFinite() || !B.allFinite()) fail("A and B must be finite");
  if (FreeEntryCount(mask) == 0) fail("the gain mask has no free entry");
}

}  // namespace stabilis::design
