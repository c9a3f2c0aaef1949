<?xml version="1.0"?>
<!--
  Example robot for Vantage, written the way vendors ship robots: a rover (a differential-drive
  base) with a mast and a pan-tilt head carrying a camera in a REP-103 optical frame
  (camera_optical_frame: z forward, x right, y down). Mesh collision and visual geometry
  referenced as package://pantilt_rover_description/meshes/....

  As in rover_arm.urdf, the base pose is three joints (prismatic x, prismatic y, continuous yaw)
  declared a differential drive by <vantage:differential_drive>, and the camera is chosen by config
  (data/robots/examples/pantilt_rover.yaml). State order: base_x, base_y, base_theta, head_pan,
  head_tilt (positive looks down). head_pan has no velocity limit: it gets robot.default_velocity,
  with a warning.
-->
<robot name="pantilt_rover" xmlns:vantage="https://vantage.invalid/urdf">
  <vantage:differential_drive x="base_x" y="base_y" theta="base_theta"/>

  <material name="dark"><color rgba="0.22 0.24 0.28 1"/></material>
  <material name="blue"><color rgba="0.20 0.42 0.75 1"/></material>

  <link name="world"/>
  <link name="base_x_link"/>
  <link name="base_y_link"/>
  <link name="base_footprint"/>
  <link name="base_link">
    <visual>
      <geometry><mesh filename="package://pantilt_rover_description/meshes/base.stl"/></geometry>
      <material name="blue"/>
    </visual>
    <collision>
      <geometry><mesh filename="package://pantilt_rover_description/meshes/base.stl"/></geometry>
    </collision>
  </link>
  <link name="left_wheel">
    <visual>
      <origin xyz="0 0 0" rpy="1.5707963267949 0 0"/>
      <geometry><cylinder radius="0.05" length="0.04"/></geometry>
      <material name="dark"/>
    </visual>
  </link>
  <link name="right_wheel">
    <visual>
      <origin xyz="0 0 0" rpy="1.5707963267949 0 0"/>
      <geometry><cylinder radius="0.05" length="0.04"/></geometry>
      <material name="dark"/>
    </visual>
  </link>
  <link name="caster">
    <visual><geometry><sphere radius="0.03"/></geometry><material name="dark"/></visual>
  </link>
  <link name="mast_link">
    <visual>
      <geometry><mesh filename="package://pantilt_rover_description/meshes/mast.stl"/></geometry>
      <material name="dark"/>
    </visual>
    <collision>
      <geometry><mesh filename="package://pantilt_rover_description/meshes/mast.stl"/></geometry>
    </collision>
  </link>
  <link name="head_pan_link">
    <visual>
      <geometry><mesh filename="package://pantilt_rover_description/meshes/pan.obj"/></geometry>
      <material name="blue"/>
    </visual>
    <collision>
      <geometry><mesh filename="package://pantilt_rover_description/meshes/pan.obj"/></geometry>
    </collision>
  </link>
  <link name="head_tilt_link">
    <visual>
      <geometry><mesh filename="package://pantilt_rover_description/meshes/head.stl"/></geometry>
      <material name="dark"/>
    </visual>
    <collision>
      <geometry><mesh filename="package://pantilt_rover_description/meshes/head.stl"/></geometry>
    </collision>
  </link>
  <link name="camera_link">
    <visual>
      <origin xyz="-0.005 0 0" rpy="0 1.5707963267949 0"/>
      <geometry><cylinder radius="0.02" length="0.01"/></geometry>
      <material name="blue"/>
    </visual>
  </link>
  <link name="camera_optical_frame"/>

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
    <parent link="base_y_link"/><child link="base_footprint"/>
    <axis xyz="0 0 1"/>
    <limit velocity="1.0" effort="100"/>
  </joint>
  <joint name="base_joint" type="fixed">
    <parent link="base_footprint"/><child link="base_link"/>
    <origin xyz="0 0 0.05" rpy="0 0 0"/>
  </joint>
  <joint name="left_wheel_joint" type="fixed">
    <parent link="base_link"/><child link="left_wheel"/>
    <origin xyz="0 0.21 0" rpy="0 0 0"/>
  </joint>
  <joint name="right_wheel_joint" type="fixed">
    <parent link="base_link"/><child link="right_wheel"/>
    <origin xyz="0 -0.21 0" rpy="0 0 0"/>
  </joint>
  <joint name="caster_joint" type="fixed">
    <parent link="base_link"/><child link="caster"/>
    <origin xyz="-0.18 0 -0.02" rpy="0 0 0"/>
  </joint>
  <joint name="mast_joint" type="fixed">
    <parent link="base_link"/><child link="mast_link"/>
    <origin xyz="0 0 0.25" rpy="0 0 0"/>
  </joint>
  <joint name="head_pan_joint" type="continuous">
    <parent link="mast_link"/><child link="head_pan_link"/>
    <origin xyz="0 0 0.65" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit effort="5"/>
  </joint>
  <joint name="head_tilt_joint" type="revolute">
    <parent link="head_pan_link"/><child link="head_tilt_link"/>
    <origin xyz="0 0 0.08" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-0.8" upper="1.3" velocity="1.0" effort="5"/>
  </joint>
  <joint name="camera_joint" type="fixed">
    <parent link="head_tilt_link"/><child link="camera_link"/>
    <origin xyz="0.05 0 0" rpy="0 0 0"/>
  </joint>
  <!-- REP-103: the optical frame looks along +z with x right, y down. -->
  <joint name="camera_optical_joint" type="fixed">
    <parent link="camera_link"/><child link="camera_optical_frame"/>
    <origin xyz="0 0 0" rpy="-1.5707963267949 0 -1.5707963267949"/>
  </joint>
</robot>
