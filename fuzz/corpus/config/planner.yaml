planner:
  planner: rs
  vertices: 2000
  step: 0.25
recon:
  seed: 18446744073709551615
  max_scans: 3
