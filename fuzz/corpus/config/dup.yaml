planner:
  vertices: 1
  vertices: 2
