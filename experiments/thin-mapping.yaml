# Mapping rules for surfaces thinner than a voxel (map.protect_surface, map.keep_unseen_sides):
# off (OctoMap's update, the default so far), keep_unseen_sides alone, and both. The bunny, the
# stick figure (limbs of 16 mm in 2 cm voxels), the 18-part spider and the box, 15 scans, 10
# seeds, otherwise the default settings. Coverage is of the observable surface and of the whole.
name: thin-mapping
description: coverage with and without the thin-surface mapping rules
base_config: ../configs/paper.yaml   # measured with the paper's planner and utility (the defaults until issue 16)
base:
  recon: {max_scans: 15}
sweep:
  scene.object: [bunny, stick_figure, spider, box]
  map.protect_surface, map.keep_unseen_sides: [[false, false], [false, true], [true, true]]
seeds: {count: 10, first: 1}
quick:
  seeds: 2
  max_vertices: 1000
  max_scans: 4
