stabilis: 1
name: t
parameters: {p: 10^300}
states: [x]
inputs: [u]
dynamics: {x: u}
operating_point: {states: [p^p], inputs: [0]}
