<?xml version="1.0"?>
<!-- A Pioneer 3-DX-like differential-drive base: 0.455 x 0.381 m body,
     two 0.195 m drive wheels on continuous joints, a passive rear caster
     (a frictionless ball). The body's +x axis is the robot's front. -->
<robot name="pioneer">
  <link name="chassis">
    <inertial>
      <origin xyz="0 0 0.16"/>
      <mass value="9.0"/>
      <inertia ixx="0.14" ixy="0" ixz="0" iyy="0.18" iyz="0" izz="0.26"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0.16"/>
      <geometry><box size="0.455 0.381 0.18"/></geometry>
      <material name="red"><color rgba="0.75 0.1 0.1 1"/></material>
    </visual>
    <collision>
      <origin xyz="0 0 0.16"/>
      <geometry><box size="0.455 0.381 0.18"/></geometry>
    </collision>
  </link>
  <link name="left_wheel">
    <inertial>
      <mass value="0.5"/>
      <inertia ixx="0.0013" ixy="0" ixz="0" iyy="0.0013" iyz="0" izz="0.0024"/>
    </inertial>
    <visual>
      <origin rpy="1.5708 0 0"/>
      <geometry><cylinder radius="0.0975" length="0.047"/></geometry>
      <material name="black"><color rgba="0.05 0.05 0.05 1"/></material>
    </visual>
    <collision>
      <origin rpy="1.5708 0 0"/>
      <geometry><cylinder radius="0.0975" length="0.047"/></geometry>
    </collision>
  </link>
  <link name="right_wheel">
    <inertial>
      <mass value="0.5"/>
      <inertia ixx="0.0013" ixy="0" ixz="0" iyy="0.0013" iyz="0" izz="0.0024"/>
    </inertial>
    <visual>
      <origin rpy="1.5708 0 0"/>
      <geometry><cylinder radius="0.0975" length="0.047"/></geometry>
      <material name="black"><color rgba="0.05 0.05 0.05 1"/></material>
    </visual>
    <collision>
      <origin rpy="1.5708 0 0"/>
      <geometry><cylinder radius="0.0975" length="0.047"/></geometry>
    </collision>
  </link>
  <link name="caster">
    <inertial>
      <mass value="0.2"/>
      <inertia ixx="0.0001" ixy="0" ixz="0" iyy="0.0001" iyz="0" izz="0.0001"/>
    </inertial>
    <visual>
      <geometry><sphere radius="0.0375"/></geometry>
      <material name="grey"><color rgba="0.5 0.5 0.5 1"/></material>
    </visual>
    <collision>
      <geometry><sphere radius="0.0375"/></geometry>
    </collision>
  </link>
  <joint name="left_wheel_joint" type="continuous">
    <parent link="chassis"/>
    <child link="left_wheel"/>
    <origin xyz="0.0 0.2145 0.0975"/>
    <axis xyz="0 1 0"/>
  </joint>
  <joint name="right_wheel_joint" type="continuous">
    <parent link="chassis"/>
    <child link="right_wheel"/>
    <origin xyz="0.0 -0.2145 0.0975"/>
    <axis xyz="0 1 0"/>
  </joint>
  <joint name="caster_joint" type="fixed">
    <parent link="chassis"/>
    <child link="caster"/>
    <origin xyz="-0.19 0 0.0375"/>
  </joint>
</robot>
