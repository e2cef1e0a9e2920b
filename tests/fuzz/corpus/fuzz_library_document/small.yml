# bblib library document (docs/library_format.md)
casebases:
  - behaviors:
      - name: topology_0
        type: graph
        graph:
          edges:
            - {fromNodeId: 2, fromNodeOutputIdx: 0, toNodeId: 14, toNodeInputIdx: 0, weight: 0.5}
          nodes:
            - {id: 2, type: INPUT, inputs: [{idx: 0, bias: 0, default: 0.0, type: SUM}]}
            - {id: 14, type: OUTPUT, inputs: [{idx: 0, bias: 0, default: 0.0, type: SUM}]}
    configurations:
      - {name: "g", topology: topology_0, merge_type: weighted, behaviors: {topology_0: 1}}
    experiences:
      - {origin: "", experience_id: "x:1", committed_at_ms: 0, configuration: g, setup: "sim:ode-v1", source: s, outcome: ok, state: {slope_x: -40}, performance: {velocity_x: {mean: -0.0}}}
    schema:
      name: tiny
      state_features: [{name: slope_x, unit: deg, min: -40, max: 40, step: 5, weight: 1}]
      performance_features: [{name: velocity_x, unit: mm/s, min: -200, max: 200, kind: action}]
      parameters: []
format: bblib-library
version: 1
