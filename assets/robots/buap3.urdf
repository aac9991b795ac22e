<?xml version="1.0"?>
<!-- Seed 003's three-joint direct-drive arm (Brazo's `model = "buap3"`, its surrogate
     parameters: the CICESE arm's two links on a base turning about the vertical), written as
     URDF by Brazo. z up. The base turns about +z (a massless turret whose inertia about z is
     1 kg m^2, half that about x and y); shoulder and elbow turn about -y, angles from the
     downward vertical, the links hanging along -z. Effort limits 15, 50 and 5 N m (the seed's
     motors, the tau_max of its rule (30)). Friction (1.0, 2.288, 0.175 N m s/rad) is written
     as <dynamics damping>: Brazo's friction B unless the scenario writes `friction_nm_s_rad`.
     Its M, C, g equal the closed form to 1e-12 (crates/sim/tests/tree_arms.rs). -->
<robot name="buap3">
  <link name="base"/>
  <joint name="base_yaw" type="continuous">
    <parent link="base"/>
    <child link="turret"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit effort="15.0" velocity="10.0"/>
    <dynamics damping="1.0"/>
  </joint>
  <link name="turret">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0"/>
      <inertia ixx="0.5" ixy="0" ixz="0" iyy="0.5" iyz="0" izz="1.0"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0.05" rpy="0 0 0"/>
      <geometry><cylinder radius="0.08" length="0.1"/></geometry>
    </visual>
  </link>
  <joint name="shoulder" type="continuous">
    <parent link="turret"/>
    <child link="upper_arm"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 -1 0"/>
    <limit effort="50.0" velocity="10.0"/>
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
    <limit effort="5.0" velocity="10.0"/>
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
