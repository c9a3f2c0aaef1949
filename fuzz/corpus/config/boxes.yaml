map:
  resolution: 0.05
  workspace: {min: [-1, -1, 0], max: [1, 1, 2]}
  object_box: {min: [-0.3, -0.3, 0.43], max: [0.3, 0.3, 0.9]}
robot:
  initial_state: [-1.7, 0, 0, 0, 1.57, -1.57, 0, 0]
  collision_check: discrete
scene:
  object: sphere
  floor: false
