# The rover with a pan-tilt camera head (pantilt_rover_description/urdf/pantilt_rover.urdf), as a
# vendor URDF is used: the camera's optical frame as the sensor, meshes found through package://.
# Paths are relative to the folder Vantage runs in (here: the repository's root).
#   vantage reconstruct --config data/robots/examples/pantilt_rover.yaml
robot:
  urdf: data/robots/examples/pantilt_rover_description/urdf/pantilt_rover.urdf
  sensor_link: camera_optical_frame
  sensor_convention: optical
  initial_state: [-1.5, 0, 0, 0, 0.35]
