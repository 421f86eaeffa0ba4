# Test data (tests/cli): two tanks, and the valve fills only the first; the second drains on its
# own (its mode -2 is uncontrollable). A full-K spectrum that leaves -2 out cannot be placed.
stabilis: 1
name: uncontrollable_tanks
title: Two tanks, one valve
states:
  - {name: level_a, unit: m}
  - {name: level_b, unit: m}
inputs:
  - {name: valve, unit: m3/s}
dynamics:
  level_a: -level_a + valve
  level_b: -2*level_b
operating_point: {states: [0, 0], inputs: [0]}
controller:
  structure: full
  eigenvalues: [-3, -4]
