// The input-affine form of a plant spec: ẋ = f(x) + Σᵢ gᵢ(x) uᵢ, y = h(x).
//
// Borisevich & Schullerus, eq. (1): m inputs, m outputs, n states. The spec gives one
// expression f(x, u) per state; MakeAffineModel splits it symbolically into the drift
// f(x) = f(x, 0) and the input vector fields gᵢ(x) = ∂f/∂uᵢ, after checking that f is affine in
// u, i.e. ∂²f/∂uᵢ∂uⱼ ≡ 0 (after GiNaC normal()) for every pair (i, j), i = j included.
//
// Parameters are replaced by their exact values (rationals where the spec's data are
// decimals), so every expression below is a function of the state symbols only, and
// comparisons such as (a − b).normal() == 0 are exact.
#pragma once

#include <ginac/ginac.h>

#include <string>
#include <vector>

#include "stabilis/model/plant_model.hpp"
#include "stabilis/model/spec.hpp"

namespace stabilis::homotopy {

// ẋ = f(x) + g(x) u, y = h(x) (eq. (1)). Symbols are the spec's own (state and input order).
struct AffineModel {
  std::vector<GiNaC::symbol> x;  // n states
  std::vector<GiNaC::symbol> u;  // m inputs
  std::vector<std::string> state_names, input_names, output_names;
  std::vector<GiNaC::ex> f;  // n: the drift f(x) = f(x, u = 0), normal()-ised
  model::ExprMatrix g;       // n×m: column i is gᵢ(x) = ∂f/∂uᵢ, normal()-ised
  std::vector<GiNaC::ex> h;  // m outputs h(x)

  int n() const { return static_cast<int>(x.size()); }
  int m() const { return static_cast<int>(u.size()); }
  // The i-th input vector field as a column.
  std::vector<GiNaC::ex> g_column(int i) const;
};

// Splits a spec's dynamics into eq. (1).
// @throws InputError at the dynamics entry of state k (spec.dynamics_where[k]) naming the input
//         that enters f_k non-affinely ("... enters the dynamics of 'x' non-affinely ...");
//         at the `outputs` section when the spec has no outputs or their number differs from
//         the number of inputs (the method of the paper is for square systems, eq. (1)).
AffineModel MakeAffineModel(const model::PlantSpec& spec);

// The outer model of a cascade (homotopy.inner_loop): the states not in `inner` (spec state
// indices) with the `inner` states as its inputs, in that order (the paper's eq. (28) with the
// currents as inputs, eq. (34)). @throws InputError when a plant input enters an outer state's
// dynamics, an inner state enters non-affinely, an output depends on an inner state, or the
// numbers of outputs and inner states differ.
AffineModel MakeCascadeAffineModel(const model::PlantSpec& spec, const std::vector<int>& inner);

// The same plant with outputs h_j − y_ref_j, so that output zeroing (Definition 1) regulates y
// to the set point y_ref (each double taken as the exact rational it is).
// @pre y_ref.size() == model.m().
AffineModel ShiftOutputs(const AffineModel& model, const std::vector<double>& y_ref);

}  // namespace stabilis::homotopy
