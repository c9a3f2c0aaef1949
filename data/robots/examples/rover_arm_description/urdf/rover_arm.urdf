<?xml version="1.0"?>
<!--
  Example robot for Vantage, written the way vendors ship robots: a rover (a differential-drive
  base) carrying a 6-DOF arm with a wrist camera. Mesh collision and visual geometry referenced
  as package://rover_arm_description/meshes/..., the camera in a REP-103 optical frame
  (camera_optical_frame: z forward, x right, y down), the usual base_footprint / base_link frames.

  What Vantage needs beyond a vendor file, and why:
  - The base pose is three joints (prismatic x, prismatic y, continuous yaw) declared a
    differential drive by <vantage:differential_drive>: Vantage plans in joint space, and a URDF
    has no joint for a base on the floor (vendors leave it floating or planar, or a planner adds
    it). Steering then moves the base only as a differential drive can (no sideways motion).
  - The wheels are fixed joints: Vantage plans the base pose, not the wheel angles.
  - The sensor is chosen by config: robot.sensor_link: camera_optical_frame and
    robot.sensor_convention: optical (data/robots/examples/rover_arm.yaml).
  State order: base_x, base_y, base_theta, then shoulder_pan, shoulder_lift, elbow, wrist_1,
  wrist_2, wrist_3. All arm joints at 0 stretch the arm straight ahead (+x of the base);
  a positive shoulder_lift, elbow or wrist_1 turns it down. The elbow has no velocity limit and
  wrist_3 no <limit> at all: both get robot.default_velocity, with a warning.
-->
<robot name="rover_arm" xmlns:vantage="https://vantage.invalid/urdf">
  <vantage:differential_drive x="base_x" y="base_y" theta="base_theta"/>

  <material name="dark"><color rgba="0.25 0.27 0.30 1"/></material>
  <material name="orange"><color rgba="0.93 0.52 0.18 1"/></material>
  <material name="light"><color rgba="0.80 0.82 0.85 1"/></material>

  <link name="world"/>
  <link name="base_x_link"/>
  <link name="base_y_link"/>
  <link name="base_footprint"/>
  <link name="base_link">
    <visual>
      <geometry><mesh filename="package://rover_arm_description/meshes/base.stl"/></geometry>
      <material name="dark"/>
    </visual>
    <collision>
      <geometry><mesh filename="package://rover_arm_description/meshes/base.stl"/></geometry>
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
  <link name="mast_link">
    <visual>
      <geometry><mesh filename="package://rover_arm_description/meshes/mast.stl"/></geometry>
      <material name="light"/>
    </visual>
    <collision>
      <geometry><mesh filename="package://rover_arm_description/meshes/mast.stl"/></geometry>
    </collision>
  </link>
  <link name="shoulder_link">
    <visual>
      <geometry><mesh filename="package://rover_arm_description/meshes/shoulder.obj"/></geometry>
      <material name="orange"/>
    </visual>
    <collision>
      <geometry><mesh filename="package://rover_arm_description/meshes/shoulder.obj"/></geometry>
    </collision>
  </link>
  <link name="upper_arm_link">
    <visual>
      <geometry><mesh filename="package://rover_arm_description/meshes/upper_arm.stl"/></geometry>
      <material name="light"/>
    </visual>
    <collision>
      <geometry><mesh filename="package://rover_arm_description/meshes/upper_arm.stl"/></geometry>
    </collision>
  </link>
  <link name="forearm_link">
    <visual>
      <geometry><mesh filename="package://rover_arm_description/meshes/forearm.stl"/></geometry>
      <material name="light"/>
    </visual>
    <collision>
      <geometry><mesh filename="package://rover_arm_description/meshes/forearm.stl"/></geometry>
    </collision>
  </link>
  <link name="wrist_1_link">
    <visual>
      <geometry><mesh filename="package://rover_arm_description/meshes/wrist.obj"/></geometry>
      <material name="orange"/>
    </visual>
    <collision>
      <geometry><mesh filename="package://rover_arm_description/meshes/wrist.obj"/></geometry>
    </collision>
  </link>
  <link name="wrist_2_link">
    <visual>
      <origin xyz="0 0 0" rpy="1.5707963267949 0 0"/>
      <geometry><mesh filename="package://rover_arm_description/meshes/wrist.obj"/></geometry>
      <material name="orange"/>
    </visual>
    <collision>
      <origin xyz="0 0 0" rpy="1.5707963267949 0 0"/>
      <geometry><mesh filename="package://rover_arm_description/meshes/wrist.obj"/></geometry>
    </collision>
  </link>
  <link name="wrist_3_link">
    <visual>
      <origin xyz="0.025 0 0" rpy="0 1.5707963267949 0"/>
      <geometry><cylinder radius="0.03" length="0.02"/></geometry>
      <material name="dark"/>
    </visual>
  </link>
  <link name="camera_link">
    <visual>
      <geometry><mesh filename="package://rover_arm_description/meshes/camera.stl"/></geometry>
      <material name="dark"/>
    </visual>
    <collision>
      <geometry><mesh filename="package://rover_arm_description/meshes/camera.stl"/></geometry>
    </collision>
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
    <origin xyz="0 0.22 0" rpy="0 0 0"/>
  </joint>
  <joint name="right_wheel_joint" type="fixed">
    <parent link="base_link"/><child link="right_wheel"/>
    <origin xyz="0 -0.22 0" rpy="0 0 0"/>
  </joint>
  <joint name="mast_joint" type="fixed">
    <parent link="base_link"/><child link="mast_link"/>
    <origin xyz="0.12 0 0.32" rpy="0 0 0"/>
  </joint>
  <joint name="shoulder_pan_joint" type="revolute">
    <parent link="mast_link"/><child link="shoulder_link"/>
    <origin xyz="0 0 0.45" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.8" upper="2.8" velocity="1.0" effort="50"/>
  </joint>
  <joint name="shoulder_lift_joint" type="revolute">
    <parent link="shoulder_link"/><child link="upper_arm_link"/>
    <origin xyz="0 0 0.15" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-1.6" upper="1.6" velocity="1.0" effort="50"/>
  </joint>
  <joint name="elbow_joint" type="revolute">
    <parent link="upper_arm_link"/><child link="forearm_link"/>
    <origin xyz="0.30 0 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2.6" upper="2.6" effort="30"/>
  </joint>
  <joint name="wrist_1_joint" type="revolute">
    <parent link="forearm_link"/><child link="wrist_1_link"/>
    <origin xyz="0.25 0 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2.6" upper="2.6" velocity="1.5" effort="10"/>
  </joint>
  <joint name="wrist_2_joint" type="revolute">
    <parent link="wrist_1_link"/><child link="wrist_2_link"/>
    <origin xyz="0.08 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.8" upper="2.8" velocity="1.5" effort="10"/>
  </joint>
  <joint name="wrist_3_joint" type="continuous">
    <parent link="wrist_2_link"/><child link="wrist_3_link"/>
    <origin xyz="0.08 0 0" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
  </joint>
  <joint name="camera_joint" type="fixed">
    <parent link="wrist_3_link"/><child link="camera_link"/>
    <origin xyz="0.07 0 0" rpy="0 0 0"/>
  </joint>
  <!-- REP-103: the optical frame looks along +z with x right, y down. -->
  <joint name="camera_optical_joint" type="fixed">
    <parent link="camera_link"/><child link="camera_optical_frame"/>
    <origin xyz="0 0 0" rpy="-1.5707963267949 0 -1.5707963267949"/>
  </joint>
</robot>
