<?xml version="1.0"?>
<!--
  Vantage free-flying sensor: a 6-DOF sensor pose (x, y, z, yaw, pitch, roll) for comparison
  with view-space methods. State order: x, y, z [m] (prismatic, within the workspace
  [-1.8, 1.8]^2 x [0, 2] m), yaw (continuous, about z), pitch (about the yawed y axis; positive
  looks down), roll (continuous, about the optical axis), so the sensor pose is
  poseFromXyzRpy(x, y, z, roll, pitch, yaw). The body is a sphere of radius 5 cm around the
  sensor. Velocity limits 0.5 m/s and 1 rad/s.
-->
<robot name="free_flyer" xmlns:vantage="https://vantage.invalid/urdf">
  <vantage:sensor link="sensor"/>
  <vantage:initial_state values="-1.3 0 0.69 0 0 0"/>

  <link name="world"/>
  <link name="x_link"/>
  <link name="y_link"/>
  <link name="z_link"/>
  <link name="yaw_link"/>
  <link name="pitch_link"/>
  <link name="sensor">
    <collision>
      <origin xyz="nan 0 0" rpy="0 0 0"/>
      <geometry><sphere radius="0.05"/></geometry>
    </collision>
  </link>

  <joint name="x" type="prismatic">
    <parent link="world"/><child link="x_link"/>
    <axis xyz="1 0 0"/>
    <limit lower="-1.8" upper="1.8" velocity="0.5" effort="10"/>
  </joint>
  <joint name="y" type="prismatic">
    <parent link="x_link"/><child link="y_link"/>
    <axis xyz="0 1 0"/>
    <limit lower="-1.8" upper="1.8" velocity="0.5" effort="10"/>
  </joint>
  <joint name="z" type="prismatic">
    <parent link="y_link"/><child link="z_link"/>
    <axis xyz="0 0 1"/>
    <limit lower="0" upper="2" velocity="0.5" effort="10"/>
  </joint>
  <joint name="yaw" type="continuous">
    <parent link="z_link"/><child link="yaw_link"/>
    <axis xyz="0 0 1"/>
    <limit velocity="1.0" effort="10"/>
  </joint>
  <joint name="pitch" type="revolute">
    <parent link="yaw_link"/><child link="pitch_link"/>
    <axis xyz="0 1 0"/>
    <limit lower="-1.5708" upper="1.5708" velocity="1.0" effort="10"/>
  </joint>
  <joint name="roll" type="continuous">
    <parent link="pitch_link"/><child link="sensor"/>
    <axis xyz="1 0 0"/>
    <limit velocity="1.0" effort="10"/>
  </joint>
</robot>
