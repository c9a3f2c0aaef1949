# Trying harder when views add nothing (recon.stall_*): with it off (the default so far) and on
# (after 2 plans in a row whose best gain is below 2 % of the run's best, and whenever a plan
# finds no information, plan once more with 4 x K, 2 x the step and a fresh seed, and keep the
# better plan). The bunny, the box (one seed of which stalled at 88 % from scan 8) and the
# cylinder, 25 scans, 10 seeds, otherwise the default settings.
name: stalls
description: coverage with and without the stall escalation
base_config: ../configs/paper.yaml   # measured with the paper's planner and utility (the defaults until issue 16)
base:
  recon: {max_scans: 25}
sweep:
  scene.object: [bunny, box, cylinder]
  recon.stall_scans: [0, 2]
seeds: {count: 10, first: 1}
quick:
  seeds: 2
  max_vertices: 1000
  max_scans: 4
