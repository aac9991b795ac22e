<?xml version="1.0"?>
<!-- Seed 000's feeding arm (Brazo's `model = "planar2"`), written as URDF by Brazo.
     Two links in the x-z plane (z up), both joints about +y, angles from the upward vertical
     (q = 0: the arm straight up; a positive angle tilts it toward +x), point masses at the
     elbow (m1) and at the spoon tip (m2): the Lagrange model of the seed, eq. (1)-(6).
     Effort limits are the seed's 1 N m per motor. Gravity is URDF's default, -z.
     Its M, C, g equal the closed form to 1e-12 (crates/sim/tests/tree_arms.rs). -->
<robot name="planar2">
  <link name="base"/>
  <joint name="shoulder" type="continuous">
    <parent link="base"/>
    <child link="upper_arm"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit effort="1.0" velocity="20.0"/>
  </joint>
  <link name="upper_arm">
    <inertial>
      <origin xyz="0 0 0.1" rpy="0 0 0"/>
      <mass value="0.05"/>
      <inertia ixx="0" ixy="0" ixz="0" iyy="0" iyz="0" izz="0"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0.05" rpy="0 0 0"/>
      <geometry><cylinder radius="0.006" length="0.1"/></geometry>
    </visual>
  </link>
  <joint name="elbow" type="continuous">
    <parent link="upper_arm"/>
    <child link="forearm"/>
    <origin xyz="0 0 0.1" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit effort="1.0" velocity="20.0"/>
  </joint>
  <link name="forearm">
    <inertial>
      <origin xyz="0 0 0.15" rpy="0 0 0"/>
      <mass value="0.03"/>
      <inertia ixx="0" ixy="0" ixz="0" iyy="0" iyz="0" izz="0"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0.075" rpy="0 0 0"/>
      <geometry><cylinder radius="0.005" length="0.15"/></geometry>
    </visual>
  </link>
  <joint name="spoon_joint" type="fixed">
    <parent link="forearm"/>
    <child link="spoon_tip"/>
    <origin xyz="0 0 0.15" rpy="0 0 0"/>
  </joint>
  <link name="spoon_tip"/>
</robot>
