// What the direct decrease proof of a region records (decrease_region.hpp has the mathematics),
// kept with the certificate and written to design.json's certificate.decrease.
#pragma once

#include <string>

namespace stabilis::certify {

struct DecreaseRecord {
  double rate = 0.0;               // φ′: V̇ ≤ −φ′V + η on Ω_c
  double young_weight = 0.0;       // θ > 0: 2eᵀRw ≤ θV + wᵀRw/θ, so N(e) carries θ + φ′ and η = λ_max w̄²/θ
  double region_c = 0.0;           // Ω_c = {eᵀRe ≤ c} (0: no level proven)
  double region_radius = 0.0;      // √(c/λ_max(R)): the largest ball inside Ω_c
  double disturbance_bound = 0.0;  // w̄ ≥ ‖f(x*,u*)‖ + input and state disturbance terms over Ω_c
  double eta = 0.0;                // λ_max(R) w̄²/θ
  double ultimate_c = 0.0;         // η/φ′: trajectories from Ω_c enter {eᵀRe ≤ ultimate_c}
  double eps = 0.0;                // η/(λ_min(R) φ′): the level bound on ‖e‖² as t → ∞
  int boxes = 0;                   // sub-boxes examined by the designer's proof at region_c
  int discarded = 0;               // of them, outside Ω_c
  int levels = 0;                  // levels tried by the search
  bool limited_by_cap = false;     // region_c is the cap (the input bounds or the scanned range)
  std::string limited_by;          // why no larger level was proven, for people
  // The components of z = (x, u) the sub-boxes were of, when the Jacobian depends on fewer than n
  // ("theta, theta_dot, F"); empty: the state error e itself.
  std::string subdivided_in;
  // The shell extension (decrease_shell.hpp): when inner_c > 0, the Jacobian condition holds on
  // Ω_inner_c and V̇ itself is bounded on the shell inner_c ≤ eᵀRe ≤ region_c; 0: the Jacobian
  // condition on the whole Ω_c.
  double inner_c = 0.0;
  int shell_boxes = 0;             // sub-boxes examined by the designer's shell proof at region_c
  int shell_discarded = 0;         // of them, outside the shell
};

}  // namespace stabilis::certify
