name: s
base:
  planner: {vertices: 500}
sweep:
  planner.vertices: [100, 200]
  utility.metric: [fig, vuv]
seeds: {count: 2, first: 1}
quick:
  seeds: 1
  max_vertices: 50
  max_scans: 2
  set: {planner.step: 0.5}
