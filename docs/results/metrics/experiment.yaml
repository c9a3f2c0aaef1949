name: paper-metrics
description: information metrics FIG, VUV, SIG, RSV with the ORT (paper figs. 11, 12)
base:
  scene:
    object: bunny
    object_height: 0.29999999999999999
    object_x: 0
    object_y: 0
    object_yaw: 0
    table_size_x: 0.59999999999999998
    table_size_y: 0.59999999999999998
    table_height: 0.42999999999999999
    floor: true
  sensor:
    width: 176
    height: 144
    fov_h: 0.77000000000000002
    fov_v: 0.60999999999999999
    min_range: 0.40000000000000002
    max_range: 5
    noise_sigma: 0.001
  map:
    resolution: 0.02
    unknown_min: 0.45000000000000001
    unknown_max: 0.55000000000000004
    max_range: 1.8
    prob_hit: 0.69999999999999996
    prob_miss: 0.40000000000000002
    clamp_min: 0.12
    clamp_max: 0.96999999999999997
    integrate_misses: true
    workspace: {min: [-1.8, -1.8, 0], max: [1.8, 1.8, 2]}
    object_box: {min: [-0.40000000000000002, -0.40000000000000002, 0.42999999999999999], max: [0.40000000000000002, 0.40000000000000002, 0.94999999999999996]}
  eval:
    gt_density: 400000
    coverage_threshold: 0.0030000000000000001
    gt_seed: 7
    gt_max_incidence: 1.3089969389957472
  robot:
    urdf: mobile_manipulator
    initial_state: []
    collision_check: continuous
    collision_resolution: 0.02
    collision_tolerance: 0.001
    collision_margin: 0
    translation_error: 0
    rotation_error: 0
  planner:
    planner: ort
    vertices: 20000
    step: 0.29999999999999999
    time_budget_s: 0
    max_failed_extensions: 0
    rs_connect_tries: 20
    rs_connect_rounds: 4
    rs_rrt_iterations: 5000
    screen: true
    screen_keep: 0.5
    screen_min: 64
    screen_max: 128
  utility:
    metric: fig
    min_overlap: 0.5
    distance: none
    distance_lambda: 1
    full_rays: false
    ray_spacing: 0.59999999999999998
    screen_spacing: 1.25
  registration:
    enabled: true
    max_iterations: 30
    max_correspondence: 0.02
    convergence_translation: 1.0000000000000001e-05
    convergence_rotation: 1.0000000000000001e-05
    min_fitness: 0.5
  recon:
    max_scans: 25
    target_coverage: 0
    seed: 1
    threads: 0
sweep:
  utility.metric: [fig, vuv, sig, rsv]
seeds: [1, 2, 3, 4, 5, 6, 7, 8, 9, 10]
