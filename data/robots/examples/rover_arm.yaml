# The rover with a 6-DOF arm and a wrist camera (rover_arm_description/urdf/rover_arm.urdf), as a
# vendor URDF is used: the camera's optical frame as the sensor, meshes found through package://.
# Paths are relative to the folder Vantage runs in (here: the repository's root).
#   vantage reconstruct --config data/robots/examples/rover_arm.yaml
robot:
  urdf: data/robots/examples/rover_arm_description/urdf/rover_arm.urdf
  sensor_link: camera_optical_frame
  sensor_convention: optical
  initial_state: [-1.7, 0, 0, 0, 0, 0, 0.35, 0, 0]
# The time-aware utility (utility.distance: time, the default) keeps this rover's views close to
# the last one: on the bunny it ends 15 scans at 89.7, 84.2, 70.6 and 88.3 % (seeds 1 - 4), the
# back of the object unseen. Information alone (d = 1) drives it around: 95.4, 96.4, 96.7, 95.7 %.
utility:
  distance: none
