<?xml version="1.0"?>
<!--
  Vantage default robot: an 8-DOF mobile manipulator (a differential-drive base carrying a
  5-DOF Katana-like arm with an eye-in-hand range sensor), after the authors' published
  configuration of the ORT-NBVS paper.

  State order (the file order of the moving joints):
    x, y [m], theta [rad] of the base, then arm joints 1..5 [rad].

  Base: planar x, y (prismatic) and yaw theta (continuous) joints, declared a differential
  drive by <vantage:differential_drive> (steering never moves it sideways). Cylinder of
  diameter 0.4 m, a column carrying the arm mount.

  Arm: mounted on the base at (0.23, 0, 0.775) m with pitch 1.579 rad. Modified DH (Craig):
  T_i = RotX(alpha_{i-1}) TransX(a_{i-1}) RotZ(theta_i) TransZ(d_i), with
    alpha = (0, 1.57, 0, 0, -1.57), a = (0, 0, 0.19, 0.139, 0), d = (0, 0, 0, 0, 0.1473).
  RotZ and TransZ commute, so each URDF joint origin is RotX(alpha) TransX(a) TransZ(d):
    xyz = (a, -d sin(alpha), d cos(alpha)), rpy = (alpha, 0, 0), axis z.

  Sensor: offset from the flange (frame 5) by (-0.030, 0.078, -0.135) m with yaw pi; that frame
  is the link `sensor_mount` (the authors' sensor frame). With the literal facts, its +z axis is
  the one that looks at the object from the initial state (-1.7, 0, 0, 0, 1.57, -1.57, 0, 0):
  +z = (1.000, 0, -0.008) in the world, pointing from the sensor at (-1.27, 0.08, 0.66) m to
  within 0.07 rad of the object box centre, while its +x axis points straight up. So the
  authors' optical axis is +z (camera convention). Vantage's sensor frame looks along +x with
  y left and z up, hence the link `sensor` = sensor_mount * Ry(-pi/2) Rx(pi), i.e. rpy
  (pi, -pi/2, 0): sensor x = mount z (optical axis), sensor y = -mount y, sensor z = mount x.
  From the initial state the sensor then looks along world +x with z up, at the object box.

  Limits: x, y in [-1.9, 1.9] m, theta wraps, joints [-1.57, 1.57], [0, 2.09], [-2.09, 1.92],
  [-3.32, 0.44], [-1.57, 1.57] rad. Velocity limits: base 0.5 m/s and 1 rad/s, arm 1 rad/s.
  Arm link geometry: cylinders of Katana-like size (radius 3-5 cm).
-->
<robot name="mobile_manipulator" xmlns:vantage="https://vantage.invalid/urdf">
  <vantage:differential_drive x="base_x" y="base_y" theta="base_theta"/>
  <vantage:sensor link="sensor"/>
  <vantage:initial_state values="-1.7 0 0 0 1.57 -1.57 0 0"/>

  <link name="world"/>
  <link name="base_x_link"/>
  <link name="base_y_link"/>
  <link name="base_link">
    <!-- the differential-drive base: cylinder of diameter 0.4 m, 0.4 m tall -->
    <collision>
      <origin xyz="0 0 0.2" rpy="0 0 0"/>
      <geometry><cylinder radius="0.2" length="0.4"/></geometry>
    </collision>
    <!-- column carrying the arm (up to the arm mount; the arm base link1 spans the last 6 cm to the mount) -->
    <collision>
      <origin xyz="0.12 0 0.6125" rpy="0 0 0"/>
      <geometry><cylinder radius="0.05" length="0.425"/></geometry>
    </collision>
  </link>
  <link name="arm_mount"/>
  <link name="arm_link1">
    <collision>
      <origin xyz="0 0 -0.03" rpy="0 0 0"/>
      <geometry><cylinder radius="0.05" length="0.06"/></geometry>
    </collision>
  </link>
  <link name="arm_link2">
    <collision>
      <origin xyz="0.095 0 0" rpy="0 1.5707963 0"/>
      <geometry><cylinder radius="0.035" length="0.19"/></geometry>
    </collision>
  </link>
  <link name="arm_link3">
    <collision>
      <origin xyz="0.0695 0 0" rpy="0 1.5707963 0"/>
      <geometry><cylinder radius="0.03" length="0.139"/></geometry>
    </collision>
  </link>
  <link name="arm_link4">
    <collision>
      <origin xyz="0 0.07365 0" rpy="-1.5707963 0 0"/>
      <geometry><cylinder radius="0.03" length="0.1473"/></geometry>
    </collision>
  </link>
  <link name="arm_link5">
    <!-- flange -->
    <collision>
      <origin xyz="0 0 0.02" rpy="0 0 0"/>
      <geometry><cylinder radius="0.03" length="0.04"/></geometry>
    </collision>
  </link>
  <link name="sensor_mount"/>
  <link name="sensor">
    <!-- time-of-flight camera body behind the optical centre -->
    <collision>
      <origin xyz="-0.02 0 0" rpy="0 0 0"/>
      <geometry><box size="0.04 0.045 0.06"/></geometry>
    </collision>
  </link>

  <joint name="base_x" type="prismatic">
    <parent link="world"/><child link="base_x_link"/>
    <axis xyz="1 0 0"/>
    <limit lower="-1.9" upper="1.9" velocity="0.5" effort="100"/>
  </joint>
  <joint name="base_y" type="prismatic">
    <parent link="base_x_link"/><child link="base_y_link"/>
    <axis xyz="0 1 0"/>
    <limit lower="-1.9" upper="1.9" velocity="0.5" effort="100"/>
  </joint>
  <joint name="base_theta" type="continuous">
    <parent link="base_y_link"/><child link="base_link"/>
    <axis xyz="0 0 1"/>
    <limit velocity="1.0" effort="100"/>
  </joint>
  <joint name="arm_mount_joint" type="fixed">
    <parent link="base_link"/><child link="arm_mount"/>
    <origin xyz="0.23 0 0.775" rpy="0 1.579 0"/>
  </joint>
  <joint name="arm_joint1" type="revolute">
    <parent link="arm_mount"/><child link="arm_link1"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-1.57" upper="1.57" velocity="1.0" effort="10"/>
  </joint>
  <joint name="arm_joint2" type="revolute">
    <parent link="arm_link1"/><child link="arm_link2"/>
    <origin xyz="0 0 0" rpy="1.57 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="0" upper="2.09" velocity="1.0" effort="10"/>
  </joint>
  <joint name="arm_joint3" type="revolute">
    <parent link="arm_link2"/><child link="arm_link3"/>
    <origin xyz="0.19 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.09" upper="1.92" velocity="1.0" effort="10"/>
  </joint>
  <joint name="arm_joint4" type="revolute">
    <parent link="arm_link3"/><child link="arm_link4"/>
    <origin xyz="0.139 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3.32" upper="0.44" velocity="1.0" effort="10"/>
  </joint>
  <joint name="arm_joint5" type="revolute">
    <parent link="arm_link4"/><child link="arm_link5"/>
    <!-- alpha4 = -1.57, d5 = 0.1473: xyz = (0, 0.1473 sin 1.57, 0.1473 cos 1.57) -->
    <origin xyz="0 0.14729995 0.00011730" rpy="-1.57 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-1.57" upper="1.57" velocity="1.0" effort="10"/>
  </joint>
  <joint name="sensor_mount_joint" type="fixed">
    <parent link="arm_link5"/><child link="sensor_mount"/>
    <origin xyz="-0.030 0.078 -0.135" rpy="0 0 3.14159265358979"/>
  </joint>
  <joint name="sensor_joint" type="fixed">
    <parent link="sensor_mount"/><child link="sensor"/>
    <origin xyz="0 0 0" rpy="3.14159265358979 -1.5707963267949 0"/>
  </joint>
</robot>
