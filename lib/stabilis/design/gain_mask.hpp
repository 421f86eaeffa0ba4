// Gain masks: which entries of the state-feedback gain K may be non-zero.
//
// Convention (Rubio 2018 eq. (2), (7)): u = −K x, A_C = A − B K, with A ∈ ℝ^{n×n},
// B ∈ ℝ^{n×m}, K ∈ ℝ^{m×n}. A GainMask is an m×n boolean matrix; mask(i, j) == true means
// K(i, j) is a free design variable (input i feeds back state j); false entries are held at 0.
//
// The paper's "main-state" feedback (Rubio 2018 §2, §5.1.2, §5.2.2) is such a mask: fuel cell
// uᵢ ← xᵢ; manipulator u₁ ← x₁,x₂; u₂ ← x₃,x₄; u₃ ← x₅,x₆. `FullMask` frees every entry;
// `AutoMask` derives a main-state mask from the sparsity of A and B (rule documented below).
//
// Indices in this API are 0-based; the spec/CLI layer converts from 1-based user indices.
#pragma once

#include <string>
#include <utility>
#include <vector>

#include <Eigen/Core>

namespace stabilis::design {

using GainMask = Eigen::Matrix<bool, Eigen::Dynamic, Eigen::Dynamic>;  // m×n, true = free entry

// Every entry free (ordinary full state feedback).
GainMask FullMask(int m, int n);

// Mask from a list, per input i, of the (0-based) states it feeds back.
// @throws stabilis::InputError if m, n < 1, states_per_input.size() != m, or an index is outside
//         [0, n) or repeated.
GainMask MaskFromLists(int m, int n, const std::vector<std::vector<int>>& states_per_input);

// The free entries in the order used to pack K into an optimisation vector: row by row
// (input 0's states in increasing order, then input 1's, ...). Each pair is (input, state).
std::vector<std::pair<int, int>> FreeEntries(const GainMask& mask);
int FreeEntryCount(const GainMask& mask);

// x = the free entries of K in FreeEntries order. @pre K has the mask's size.
Eigen::VectorXd PackFree(const Eigen::MatrixXd& K, const GainMask& mask);
// K with K(free entries) = x and zeros elsewhere. @pre x.size() == FreeEntryCount(mask).
Eigen::MatrixXd UnpackFree(const Eigen::VectorXd& x, const GainMask& mask);

// True if K has the mask's size and every entry outside the mask is exactly zero.
bool RespectsMask(const Eigen::MatrixXd& K, const GainMask& mask);

// "u1 <- x1,x2; u2 <- x3,x4" (1-based, as users write it); "u3 <- (none)" for an empty row.
std::string MaskToString(const GainMask& mask);

// The mask in the spec's names, for people: "valve feeds back level_a and level_b; pump feeds back
// nothing". A name missing from the lists (shorter or empty) is x<i> / u<j>, 1-based.
std::string MaskToText(const GainMask& mask, const std::vector<std::string>& state_names,
                       const std::vector<std::string>& input_names);

// Checks the shape shared by every structured-gain problem: A square n×n (n ≥ 1), B n×m
// (m ≥ 1), mask m×n with at least one free entry, A and B finite.
// @throws InputError whose message starts with `function`.
void CheckStructuredProblem(const std::string& function, const Eigen::MatrixXd& A, const Eigen::MatrixXd& B,
                            const GainMask& mask);

// Details of the automatic main-state rule.
struct AutoMaskResult {
  GainMask mask;                     // m×n
  std::vector<int> matched_state;    // per input, the state it is paired with (-1: none)
  bool ambiguous = false;            // the structure admits another pairing or a tie
  std::vector<int> unassigned;       // states no input reaches structurally (not fed back)
  std::string explanation;           // the rule and what it did, for reports
};

// Automatic main-state mask from the structure of (A, B).
//
// Rule (structural, entries with |a| ≤ relative_zero_tolerance · max|·| of their matrix are
// treated as zero):
//  1. Pairing. Inputs are matched one-to-one to states they actuate directly (B(i, j) ≠ 0) by a
//     maximum-cardinality bipartite matching; among maximum matchings the one maximising
//     Σ log(|B(i,j)| / max_k |B(k,j)|) is taken (each input prefers the state it drives
//     hardest, relative to its own column). Fuel cell: B is upper triangular with u₃ also
//     driving x₁, x₂, but u₁, u₂ reach only x₁, x₂, so the matching is uᵢ ↔ xᵢ.
//  2. Integrator chains. Every state not paired in step 1 is given to the input(s) nearest to it
//     in the directed graph  input j → state i  if B(i, j) ≠ 0  (length 1)  and
//     state k → state i  if A(i, k) ≠ 0, i ≠ k  (x_i integrates / is driven by x_k), where
//     input j starts at its paired state (length 0) and a path may not pass through a state
//     paired with another input. Manipulator: u₁ ↔ x₂ and ẋ₁ = x₂ gives u₁ ← x₁, x₂, etc.
//  3. Ties (a state equally near to several inputs) give the state to every tied input; a tie
//     or the existence of another maximum matching sets `ambiguous`. States reached by no input
//     are left out (`unassigned`) — structurally they cannot be steered.
// Cost: O(m²n + m·n²).
// @throws stabilis::InputError if A is not square or B.rows() != A.rows().
// The explanation names states and inputs by `state_names` / `input_names` (x<i> / u<j> where
// they are missing).
AutoMaskResult DeriveAutoMask(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B,
                              double relative_zero_tolerance = 1e-12,
                              const std::vector<std::string>& state_names = {},
                              const std::vector<std::string>& input_names = {});

// DeriveAutoMask(A, B).mask; writes the explanation to *rule_explanation if non-null.
GainMask AutoMask(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B, std::string* rule_explanation = nullptr,
                  const std::vector<std::string>& state_names = {},
                  const std::vector<std::string>& input_names = {});

}  // namespace stabilis::design
