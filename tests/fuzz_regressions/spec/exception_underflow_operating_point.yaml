stabilis: 1
name: t
states: [x]
inputs: [u]
dynamics: {x: u}
operating_point: {states: [exp(-1e4000)], inputs: [0]}
