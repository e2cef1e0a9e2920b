# topology_0: the behavior graph of the paper's planar_rigid_test3 (index-keyed Bagel dialect).
# The paper does not print it; this small graph (two inputs scaled by pipes into one summing
# output) is illustrative.
edges:
- {fromNodeId: 2, fromNodeOutputIdx: 0, toNodeId: 8, toNodeInputIdx: 0, weight: 1}
- {fromNodeId: 4, fromNodeOutputIdx: 0, toNodeId: 10, toNodeInputIdx: 0, weight: 1}
- {fromNodeId: 8, fromNodeOutputIdx: 0, toNodeId: 14, toNodeInputIdx: 0, weight: 0.5}
- {fromNodeId: 10, fromNodeOutputIdx: 0, toNodeId: 14, toNodeInputIdx: 0, weight: 0.5}
nodes:
- id: 2
  inputs:
  - {idx: 0, bias: 0, default: 0.0, type: 'SUM'}
  type: 'INPUT'
- id: 4
  inputs:
  - {idx: 0, bias: 0, default: 0.0, type: 'SUM'}
  type: 'INPUT'
- id: 8
  inputs:
  - {idx: 0, bias: 0, default: 0.0, type: 'SUM'}
  type: 'PIPE'
- id: 10
  inputs:
  - {idx: 0, bias: 0, default: 0.0, type: 'SUM'}
  type: 'PIPE'
- id: 14
  inputs:
  - {idx: 0, bias: 0, default: 0.0, type: 'SUM'}
  type: 'OUTPUT'
