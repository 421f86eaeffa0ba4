// Random nonlinear plants for the design soak (tools/soak/soak_nonlinear.cpp), written as spec
// YAML (problems/README.md) and kept beside it in a structured form that evaluates f and its
// Jacobian in doubles (for witness searches and trajectories; the exact values come from the
// parsed spec, witness.hpp).
//
// A plant ẋ = f(x, u), x ∈ ℝⁿ, u ∈ ℝᵐ, z = (x, u), is
//   f_i(z) = Σ_t a_t Π_{factors} φ(z_var)  +  o_i,
// each factor z_v^p (p = 1, 2, 3) or sin, cos, tanh, atan of one variable; the linear terms are
// the one-factor monomials. The offset o_i is a derived parameter that cancels the other terms at
// the operating point (x*, u*) written in the spec, plus a small residual r_i for a share of
// non-equilibria: f(x*, u*) = r exactly in the spec's arithmetic (x*, u* and every coefficient are
// decimals; sin(0.3) stays symbolic in the offset). Every plant's linearisation at (x*, u*) is
// controllable (the PBH test, checked in doubles with a relative margin), and the controller is
// either a random stable spectrum (`eigenvalues`, `structure: full`) or random stabilising gains
// by Bass's method, rounded to decimals: with α > −min Re λ(A) and W ≻ 0, the solution Z ≻ 0 of
//   (A + αI) Z + Z (A + αI)ᵀ = 2 B W Bᵀ
// gives K = W Bᵀ Z⁻¹ with (A − BK) Z + Z (A − BK)ᵀ = −2α Z, so every Re λ(A − BK) = −α.
//
// The robust twin (issue 23): AddParameterRanges gives, in a share of the plants, one to three of
// the coefficient parameters p_k (each appears in f) a `range: [lo, hi]` or a `tolerance: P%` of
// 1–20 %, drawn from a stream of its own after the plant, so the nominal plant of a seed is the
// one drawn before. The offsets o_i are derived parameters and follow p exactly, so f(z*; p) = r
// for every p of the box. f is affine in every p_k (one coefficient per term), so the worst of φ
// and of ‖δ‖ over the box is at a vertex (the witnesses look there first, box_loops.hpp).
#pragma once

#include <optional>
#include <random>
#include <string>
#include <vector>

#include "stabilis/linalg/dense.hpp"

namespace stabilis::soak {

// A seeded source of the random numbers the soak draws (one per process).
class Random {
 public:
  explicit Random(unsigned long seed) : rng_(seed) {}
  double Uniform(double a, double b) { return std::uniform_real_distribution<double>(a, b)(rng_); }
  double LogUniform(double a, double b);
  double Normal() { return std::normal_distribution<double>(0, 1)(rng_); }
  int Int(int a, int b) { return std::uniform_int_distribution<int>(a, b)(rng_); }
  bool Chance(double p) { return Uniform(0, 1) < p; }
  std::mt19937_64& engine() { return rng_; }

 private:
  std::mt19937_64 rng_;
};

// `value` as a decimal with `digits` significant digits (e.g. "-0.731", "1.2e-05"), and the
// double nearest to that decimal (the spec reads the decimal exactly; the design stores its
// nearest double).
struct Decimal {
  std::string text;
  double value = 0;
};
Decimal MakeDecimal(double value, int digits);

struct Factor {
  enum class Kind { kPower, kSin, kCos, kTanh, kAtan };
  Kind kind = Kind::kPower;
  int var = 0;    // index in z = (x_1 … x_n, u_1 … u_m)
  int power = 1;  // kPower only: 1, 2 or 3
};

struct Term {
  Decimal coefficient;
  std::string parameter;  // the parameter that holds the coefficient, or empty (inline)
  std::vector<Factor> factors;
};

struct Uncertainty {
  // Per channel (|d_j| ≤ bound_j) or a Euclidean-norm bound; empty / zero: none.
  bool input_per_channel = false, state_per_channel = false;
  Decimal input_norm, state_norm;
  std::vector<Decimal> input, state;
  bool any() const;
};

// A parameter's interval as written into the spec: `range: [lower, upper]` or `tolerance: P%`
// (then lower/upper are left empty; the bounds are value ∓ |value|·P/100, exactly).
struct ParameterInterval {
  std::string parameter;  // p_k
  Decimal value;          // its nominal value
  bool tolerance = false;
  Decimal lower, upper;   // range only
  Decimal percent;        // tolerance only
  // The bounds in doubles (nearest to the exact ones; for searches and descriptions).
  double Lower() const;
  double Upper() const;
  std::string Yaml() const;  // "range: [lo, hi]" or "tolerance: P%"
};

struct RandomPlant {
  int n = 0, m = 0;
  std::vector<std::vector<Term>> terms;  // n rows
  std::vector<double> offset;            // o_i in doubles (0 when the row has none)
  std::vector<Decimal> x_star, u_star;   // the operating point as written
  std::vector<Decimal> residual;         // r_i = f_i(x*, u*) as intended (0 for equilibria)
  bool equilibrium = true;
  Uncertainty uncertainty;
  std::vector<std::optional<std::pair<Decimal, Decimal>>> input_bounds;  // m entries
  // Controller: eigenvalues (re, im) or gains (m × n decimals).
  bool by_eigenvalues = true;
  std::vector<std::pair<Decimal, Decimal>> eigenvalues;
  std::vector<std::vector<Decimal>> gains;
  double psi_max_estimate = 0;  // −2 × spectral abscissa of the intended closed loop
  std::optional<Decimal> psi;   // certificate.psi (3 % beyond ψ_max), or the default ψ_max/2
  std::optional<Decimal> sample_period;  // controller.sample_period (issue 22), or continuous
  std::vector<ParameterInterval> ranges;  // the robust twin's parameter ranges (empty: nominal)
  std::string description;      // one line: what was drawn
  std::string yaml;             // the spec

  // f(z) and ∂f/∂z (n × (n + m)) in doubles, z = (x, u).
  Eigen::VectorXd F(const Eigen::VectorXd& z) const;
  Eigen::MatrixXd Jacobian(const Eigen::VectorXd& z) const;
  // The names of the coefficient parameters p_k, in spec order.
  std::vector<std::string> ParameterNames() const;
  // The double model with the named parameters at `values` (nearest doubles) and the offsets
  // recomputed from them, as the spec's derived o_i are: the plant at one p of the box.
  RandomPlant AtParameters(const std::vector<std::pair<std::string, double>>& values) const;
};

// The spec text of `plant` with the parameters of `ranges` written with their interval
// (`pK: {value: v, range: [lo, hi]}`) and every other line as in plant.yaml (its nominal lines:
// a parameter of plant.ranges that `ranges` does not name loses its interval).
std::string SpecWithRanges(const RandomPlant& plant, const std::vector<ParameterInterval>& ranges);

// With probability `share`, gives one to three distinct coefficient parameters of the plant an
// interval of 1–20 % (a symmetric tolerance or an asymmetric range of decimals) and rewrites
// plant->yaml and plant->description; otherwise, or without parameters, leaves the plant alone.
void AddParameterRanges(RandomPlant* plant, Random& random, double share = 0.35);

struct PlantOptions {
  int max_n = 8;  // n ≤ max_n; most plants have n ≤ 5
  int max_m = 3;  // m ≤ min(n, max_m)
};

// A random plant with a controllable linearisation and a stabilising controller (retries the
// draw until both hold). `index` names the spec (soak_<index>).
RandomPlant MakeRandomPlant(Random& random, const PlantOptions& options, long index);

}  // namespace stabilis::soak
