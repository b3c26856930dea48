<?xml version="1.0"?>
<!--
  biped5: the planar 5-link running biped of biped_hill.

  This variant, biped5_free.urdf, frees the torso's pitch (the command line's torso option, free):
  motion lies in the x-z plane (x forward, z up); the base is the translation of the hip E
  (prismatic base_x, then base_z) and the torso's pitch about it (revolute base_pitch, axis
  -y: positive counterclockwise in the side view, the torso leaning back). Locked at
  base_pitch = 0 it is biped5.urdf. Each leg is
  a thigh and a shin of 0.5 m, 2 kg, uniform rods (inertia m l^2 / 12 about y).

  Coordinate conventions (q = [x_E, z_E, pitch, hip_1, knee_1, hip_2, knee_2]):
  - hip_i: axis -y, so the joint angle is the thigh angle measured from the torso's
    downward axis (the absolute thigh angle minus the pitch), positive with the knee ahead.
  - knee_i: axis +y, so the joint angle is the knee flexion beta = phi_th - phi_sh,
    positive when the knee points forward (as in a human).
  Toes are point feet: fixed frames toe_1 and toe_2 at the shin ends.
  Only primitive visual shapes are used (no mesh files).
-->
<robot name="biped5_free">
  <material name="torso_grey"><color rgba="0.55 0.55 0.6 1"/></material>
  <material name="leg1_blue"><color rgba="0.15 0.35 0.8 1"/></material>
  <material name="leg2_orange"><color rgba="0.9 0.5 0.1 1"/></material>
  <material name="toe_black"><color rgba="0.05 0.05 0.05 1"/></material>

  <link name="world"/>

  <!-- massless carriage between the two prismatic base joints -->
  <link name="base_x_carriage"/>

  <joint name="base_x" type="prismatic">
    <parent link="world"/>
    <child link="base_x_carriage"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-1000" upper="1000" effort="1e6" velocity="1e3"/>
  </joint>

  <!-- massless carriage between base_z and the torso's pitch joint -->
  <link name="base_z_carriage"/>

  <joint name="base_z" type="prismatic">
    <parent link="base_x_carriage"/>
    <child link="base_z_carriage"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-1000" upper="1000" effort="1e6" velocity="1e3"/>
  </joint>

  <joint name="base_pitch" type="revolute">
    <parent link="base_z_carriage"/>
    <child link="torso"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 -1 0"/>
    <limit lower="-3.14159" upper="3.14159" effort="0" velocity="1e3"/>
  </joint>

  <!-- torso: 58 kg, 0.5 m, its centre of mass 0.25 m above the hip E (frame origin) -->
  <link name="torso">
    <inertial>
      <origin xyz="0 0 0.25" rpy="0 0 0"/>
      <mass value="58"/>
      <inertia ixx="1.2083333333333333" ixy="0" ixz="0" iyy="1.2083333333333333" iyz="0" izz="0.0290"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0.25" rpy="0 0 0"/>
      <geometry><box size="0.12 0.2 0.5"/></geometry>
      <material name="torso_grey"/>
    </visual>
  </link>

  <joint name="hip_1" type="revolute">
    <parent link="torso"/>
    <child link="thigh_1"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 -1 0"/>
    <limit lower="-3.14159" upper="3.14159" effort="1e6" velocity="1e3"/>
  </joint>

  <link name="thigh_1">
    <inertial>
      <origin xyz="0 0 -0.25" rpy="0 0 0"/>
      <mass value="2"/>
      <inertia ixx="0.041666666666666664" ixy="0" ixz="0" iyy="0.041666666666666664" iyz="0" izz="0.0009"/>
    </inertial>
    <visual>
      <origin xyz="0 0 -0.25" rpy="0 0 0"/>
      <geometry><cylinder radius="0.03" length="0.5"/></geometry>
      <material name="leg1_blue"/>
    </visual>
  </link>

  <joint name="knee_1" type="revolute">
    <parent link="thigh_1"/>
    <child link="shin_1"/>
    <origin xyz="0 0 -0.5" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-3.14159" upper="3.14159" effort="1e6" velocity="1e3"/>
  </joint>

  <link name="shin_1">
    <inertial>
      <origin xyz="0 0 -0.25" rpy="0 0 0"/>
      <mass value="2"/>
      <inertia ixx="0.041666666666666664" ixy="0" ixz="0" iyy="0.041666666666666664" iyz="0" izz="0.0009"/>
    </inertial>
    <visual>
      <origin xyz="0 0 -0.25" rpy="0 0 0"/>
      <geometry><cylinder radius="0.025" length="0.5"/></geometry>
      <material name="leg1_blue"/>
    </visual>
  </link>

  <joint name="toe_1_joint" type="fixed">
    <parent link="shin_1"/>
    <child link="toe_1"/>
    <origin xyz="0 0 -0.5" rpy="0 0 0"/>
  </joint>

  <link name="toe_1">
    <visual>
      <geometry><sphere radius="0.03"/></geometry>
      <material name="toe_black"/>
    </visual>
  </link>

  <joint name="hip_2" type="revolute">
    <parent link="torso"/>
    <child link="thigh_2"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 -1 0"/>
    <limit lower="-3.14159" upper="3.14159" effort="1e6" velocity="1e3"/>
  </joint>

  <link name="thigh_2">
    <inertial>
      <origin xyz="0 0 -0.25" rpy="0 0 0"/>
      <mass value="2"/>
      <inertia ixx="0.041666666666666664" ixy="0" ixz="0" iyy="0.041666666666666664" iyz="0" izz="0.0009"/>
    </inertial>
    <visual>
      <origin xyz="0 0 -0.25" rpy="0 0 0"/>
      <geometry><cylinder radius="0.03" length="0.5"/></geometry>
      <material name="leg2_orange"/>
    </visual>
  </link>

  <joint name="knee_2" type="revolute">
    <parent link="thigh_2"/>
    <child link="shin_2"/>
    <origin xyz="0 0 -0.5" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-3.14159" upper="3.14159" effort="1e6" velocity="1e3"/>
  </joint>

  <link name="shin_2">
    <inertial>
      <origin xyz="0 0 -0.25" rpy="0 0 0"/>
      <mass value="2"/>
      <inertia ixx="0.041666666666666664" ixy="0" ixz="0" iyy="0.041666666666666664" iyz="0" izz="0.0009"/>
    </inertial>
    <visual>
      <origin xyz="0 0 -0.25" rpy="0 0 0"/>
      <geometry><cylinder radius="0.025" length="0.5"/></geometry>
      <material name="leg2_orange"/>
    </visual>
  </link>

  <joint name="toe_2_joint" type="fixed">
    <parent link="shin_2"/>
    <child link="toe_2"/>
    <origin xyz="0 0 -0.5" rpy="0 0 0"/>
  </joint>

  <link name="toe_2">
    <visual>
      <geometry><sphere radius="0.03"/></geometry>
      <material name="toe_black"/>
    </visual>
  </link>
</robot>
