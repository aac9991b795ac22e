<?xml version="1.0"?>
<!-- The CICESE direct-drive arm (Brazo's `model = "cicese2"`: seed 003's reference arm,
     Kelly, Santibanez and Loria's parameters), written as URDF by Brazo. Two links hanging
     in the x-z plane (z up), both joints about -y, angles from the downward vertical (q = 0:
     hanging; a positive angle swings the arm toward +x). Each link's centre of mass lies on
     its axis at lc, its moment of inertia about the centre of mass is I (about the joint
     axis; the arm is planar, so only that moment acts). Effort limits 150 and 15 N m. The
     viscous friction (2.288, 0.175 N m s/rad) is written below as <dynamics damping>: Brazo's
     friction B unless the scenario writes `friction_nm_s_rad`.
     Its M, C, g equal the closed form to 1e-12 (crates/sim/tests/tree_arms.rs). -->
<robot name="cicese2">
  <link name="base"/>
  <joint name="shoulder" type="continuous">
    <parent link="base"/>
    <child link="upper_arm"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 -1 0"/>
    <limit effort="150.0" velocity="10.0"/>
    <dynamics damping="2.288"/>
  </joint>
  <link name="upper_arm">
    <inertial>
      <origin xyz="0 0 -0.091" rpy="0 0 0"/>
      <mass value="23.902"/>
      <inertia ixx="1.266" ixy="0" ixz="0" iyy="1.266" iyz="0" izz="0"/>
    </inertial>
    <visual>
      <origin xyz="0 0 -0.225" rpy="0 0 0"/>
      <geometry><cylinder radius="0.04" length="0.45"/></geometry>
    </visual>
  </link>
  <joint name="elbow" type="continuous">
    <parent link="upper_arm"/>
    <child link="forearm"/>
    <origin xyz="0 0 -0.45" rpy="0 0 0"/>
    <axis xyz="0 -1 0"/>
    <limit effort="15.0" velocity="10.0"/>
    <dynamics damping="0.175"/>
  </joint>
  <link name="forearm">
    <inertial>
      <origin xyz="0 0 -0.048" rpy="0 0 0"/>
      <mass value="3.880"/>
      <inertia ixx="0.093" ixy="0" ixz="0" iyy="0.093" iyz="0" izz="0"/>
    </inertial>
    <visual>
      <origin xyz="0 0 -0.225" rpy="0 0 0"/>
      <geometry><cylinder radius="0.025" length="0.45"/></geometry>
    </visual>
  </link>
  <joint name="tool_joint" type="fixed">
    <parent link="forearm"/>
    <child link="tool"/>
    <origin xyz="0 0 -0.45" rpy="0 0 0"/>
  </joint>
  <link name="tool"/>
</robot>
