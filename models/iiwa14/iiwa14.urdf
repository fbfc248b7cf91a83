<?xml version="1.0"?>
<!--
  KUKA LBR iiwa 14 R820 (7 DOF), primitive shapes only, every link frame parallel to the base frame at q = 0.

  Kinematics (KUKA LBR iiwa data sheet): base to joint 2 axis 0.360 m, joint 2 to joint 4 0.420 m,
  joint 4 to joint 6 0.400 m, joint 6 to flange 0.126 m. Joint axes at q = 0 in the base frame:
  z, y, z, -y, z, y, z (DH: alpha = -pi/2, pi/2, pi/2, -pi/2, -pi/2, pi/2, 0; d = 0.36, 0, 0.42, 0, 0.4, 0, 0.126).
  Limits (KUKA specification): position +-170/120/170/120/170/120/175 deg, speed 85/85/100/75/130/135/135 deg/s,
  torque 320/320/176/176/110/40/40 N m.
  Masses, centres of mass and inertias: Drake's iiwa14 description (manipulation/models/iiwa_description,
  iiwa14_no_collision.urdf), re-expressed in these base-aligned link frames.
  Collision geometry is omitted: the co-manipulation tasks assume no contact with the arm (paper, Sec. 2).
-->
<robot name="iiwa14">
  <material name="kuka_orange"><color rgba="1.0 0.42 0.04 1.0"/></material>
  <material name="kuka_grey"><color rgba="0.55 0.55 0.55 1.0"/></material>
  <link name="link_0">
    <inertial><origin xyz="-0.1 0 0.07"/><mass value="5.0"/>
      <inertia ixx="0.05" ixy="0" ixz="0" iyy="0.06" iyz="0" izz="0.03"/></inertial>
    <visual><origin xyz="0 0 0.07875"/><geometry><cylinder radius="0.09" length="0.1575"/></geometry><material name="kuka_grey"/></visual>
  </link>
  <joint name="joint_1" type="revolute">
    <parent link="link_0"/><child link="link_1"/><origin xyz="0 0 0.1575"/><axis xyz="0 0 1"/>
    <limit lower="-2.967060" upper="2.967060" velocity="1.483530" effort="320"/>
  </joint>
  <link name="link_1">
    <inertial><origin xyz="0 -0.03 0.12"/><mass value="5.76"/>
      <inertia ixx="0.033" ixy="0" ixz="0" iyy="0.0333" iyz="0" izz="0.0123"/></inertial>
    <visual><origin xyz="0 0 0.10125"/><geometry><cylinder radius="0.075" length="0.2025"/></geometry><material name="kuka_grey"/></visual>
  </link>
  <joint name="joint_2" type="revolute">
    <parent link="link_1"/><child link="link_2"/><origin xyz="0 0 0.2025"/><axis xyz="0 1 0"/>
    <limit lower="-2.094395" upper="2.094395" velocity="1.483530" effort="320"/>
  </joint>
  <link name="link_2">
    <inertial><origin xyz="-0.0003 0.042 0.059"/><mass value="6.35"/>
      <inertia ixx="0.0305" ixy="0" ixz="0" iyy="0.011" iyz="0" izz="0.0304"/></inertial>
    <visual><origin xyz="0 0 0.10225"/><geometry><cylinder radius="0.07" length="0.2045"/></geometry><material name="kuka_orange"/></visual>
    <visual><geometry><sphere radius="0.08"/></geometry><material name="kuka_orange"/></visual>
  </link>
  <joint name="joint_3" type="revolute">
    <parent link="link_2"/><child link="link_3"/><origin xyz="0 0 0.2045"/><axis xyz="0 0 1"/>
    <limit lower="-2.967060" upper="2.967060" velocity="1.745329" effort="176"/>
  </joint>
  <link name="link_3">
    <inertial><origin xyz="0 0.03 0.13"/><mass value="3.5"/>
      <inertia ixx="0.025" ixy="0" ixz="0" iyy="0.0238" iyz="0" izz="0.0076"/></inertial>
    <visual><origin xyz="0 0 0.10775"/><geometry><cylinder radius="0.065" length="0.2155"/></geometry><material name="kuka_grey"/></visual>
  </link>
  <joint name="joint_4" type="revolute">
    <parent link="link_3"/><child link="link_4"/><origin xyz="0 0 0.2155"/><axis xyz="0 -1 0"/>
    <limit lower="-2.094395" upper="2.094395" velocity="1.308997" effort="176"/>
  </joint>
  <link name="link_4">
    <inertial><origin xyz="0 -0.034 0.067"/><mass value="3.5"/>
      <inertia ixx="0.017" ixy="0" ixz="0" iyy="0.006" iyz="0" izz="0.0164"/></inertial>
    <visual><origin xyz="0 0 0.09225"/><geometry><cylinder radius="0.065" length="0.1845"/></geometry><material name="kuka_orange"/></visual>
    <visual><geometry><sphere radius="0.075"/></geometry><material name="kuka_orange"/></visual>
  </link>
  <joint name="joint_5" type="revolute">
    <parent link="link_4"/><child link="link_5"/><origin xyz="0 0 0.1845"/><axis xyz="0 0 1"/>
    <limit lower="-2.967060" upper="2.967060" velocity="2.268928" effort="110"/>
  </joint>
  <link name="link_5">
    <inertial><origin xyz="-0.0001 -0.021 0.076"/><mass value="3.5"/>
      <inertia ixx="0.01" ixy="0" ixz="0" iyy="0.0087" iyz="0" izz="0.00449"/></inertial>
    <visual><origin xyz="0 0 0.10775"/><geometry><cylinder radius="0.06" length="0.2155"/></geometry><material name="kuka_grey"/></visual>
  </link>
  <joint name="joint_6" type="revolute">
    <parent link="link_5"/><child link="link_6"/><origin xyz="0 0 0.2155"/><axis xyz="0 1 0"/>
    <limit lower="-2.094395" upper="2.094395" velocity="2.356194" effort="40"/>
  </joint>
  <link name="link_6">
    <inertial><origin xyz="0 0.0004 0.0006"/><mass value="1.8"/>
      <inertia ixx="0.0049" ixy="0" ixz="0" iyy="0.0036" iyz="0" izz="0.0047"/></inertial>
    <visual><geometry><sphere radius="0.07"/></geometry><material name="kuka_orange"/></visual>
  </link>
  <joint name="joint_7" type="revolute">
    <parent link="link_6"/><child link="link_7"/><origin xyz="0 0 0.081"/><axis xyz="0 0 1"/>
    <limit lower="-3.054326" upper="3.054326" velocity="2.356194" effort="40"/>
  </joint>
  <link name="link_7">
    <inertial><origin xyz="0 0 0.02"/><mass value="1.2"/>
      <inertia ixx="0.001" ixy="0" ixz="0" iyy="0.001" iyz="0" izz="0.001"/></inertial>
    <visual><origin xyz="0 0 0.0225"/><geometry><cylinder radius="0.045" length="0.045"/></geometry><material name="kuka_grey"/></visual>
  </link>
  <!-- Mounting flange: the F/T sensor and tool attach here; z points out of the arm. -->
  <frame name="flange" link="link_7" xyz="0 0 0.045" rpy="0 0 0"/>
  <!-- One actuator per joint; Drake reads the torque limit from the joint's effort. -->
  <transmission type="SimpleTransmission" name="transmission_1">
    <actuator name="actuator_1"/><joint name="joint_1"/><mechanicalReduction>1</mechanicalReduction>
  </transmission>
  <transmission type="SimpleTransmission" name="transmission_2">
    <actuator name="actuator_2"/><joint name="joint_2"/><mechanicalReduction>1</mechanicalReduction>
  </transmission>
  <transmission type="SimpleTransmission" name="transmission_3">
    <actuator name="actuator_3"/><joint name="joint_3"/><mechanicalReduction>1</mechanicalReduction>
  </transmission>
  <transmission type="SimpleTransmission" name="transmission_4">
    <actuator name="actuator_4"/><joint name="joint_4"/><mechanicalReduction>1</mechanicalReduction>
  </transmission>
  <transmission type="SimpleTransmission" name="transmission_5">
    <actuator name="actuator_5"/><joint name="joint_5"/><mechanicalReduction>1</mechanicalReduction>
  </transmission>
  <transmission type="SimpleTransmission" name="transmission_6">
    <actuator name="actuator_6"/><joint name="joint_6"/><mechanicalReduction>1</mechanicalReduction>
  </transmission>
  <transmission type="SimpleTransmission" name="transmission_7">
    <actuator name="actuator_7"/><joint name="joint_7"/><mechanicalReduction>1</mechanicalReduction>
  </transmission>
</robot>
