<?xml version="1.0"?>
<!--
  KUKA LWR 4+ (7 DOF), primitive shapes only, every link frame parallel to the base frame at q = 0.

  Kinematics (KUKA LWR 4+ data sheet): base to joint 2 axis 0.3105 m, joint 2 to joint 4 0.400 m,
  joint 4 to joint 6 0.390 m, joint 6 to flange 0.078 m. Joint axes at q = 0 in the base frame:
  z, y, z, -y, z, y, z (the standard DH table of the LWR/iiwa family:
  alpha = -pi/2, pi/2, pi/2, -pi/2, -pi/2, pi/2, 0; d = 0.3105, 0, 0.4, 0, 0.39, 0, 0.078).
  Limits (KUKA LWR 4+ specification): position +-170/120/170/120/170/120/170 deg, speed
  110/110/128/128/204/184/184 deg/s, torque 176/176/100/100/100/38/38 N m.
  Masses and centres of mass: the CAD-derived values of the ISIR lwr_description model (kuka-isir/rtt_lwr).
  Rotational inertias: uniform solid cylinders of each link's envelope (radius 0.06 m, link 5 0.055 m;
  wrist link 6 a sphere of radius 0.06 m; link 7 a disk r = 0.04 m, h = 0.02 m), because the published
  tensors of the distal links are not physically plausible for their masses.
  Collision geometry is omitted: the co-manipulation tasks assume no contact with the arm (paper, Sec. 2).
-->
<robot name="lwr4">
  <material name="kuka_orange"><color rgba="1.0 0.42 0.04 1.0"/></material>
  <material name="kuka_grey"><color rgba="0.55 0.55 0.55 1.0"/></material>
  <link name="link_0">
    <inertial><origin xyz="-0.0006 0 0.0482"/><mass value="1.21"/>
      <inertia ixx="0.0030" ixy="0" ixz="0" iyy="0.0030" iyz="0" izz="0.0022"/></inertial>
    <visual><origin xyz="0 0 0.051"/><geometry><cylinder radius="0.07" length="0.102"/></geometry><material name="kuka_grey"/></visual>
  </link>
  <joint name="joint_1" type="revolute">
    <parent link="link_0"/><child link="link_1"/><origin xyz="0 0 0.102"/><axis xyz="0 0 1"/>
    <limit lower="-2.967060" upper="2.967060" velocity="1.919862" effort="176"/>
  </joint>
  <link name="link_1">
    <inertial><origin xyz="0 0.0233 0.1181"/><mass value="2.303"/>
      <inertia ixx="0.01407" ixy="0" ixz="0" iyy="0.01407" iyz="0" izz="0.004145"/></inertial>
    <visual><origin xyz="0 0 0.104"/><geometry><cylinder radius="0.06" length="0.2085"/></geometry><material name="kuka_orange"/></visual>
  </link>
  <joint name="joint_2" type="revolute">
    <parent link="link_1"/><child link="link_2"/><origin xyz="0 0 0.2085"/><axis xyz="0 1 0"/>
    <limit lower="-2.094395" upper="2.094395" velocity="1.919862" effort="176"/>
  </joint>
  <link name="link_2">
    <inertial><origin xyz="0 -0.0327 0.0737"/><mass value="2.303"/>
      <inertia ixx="0.009731" ixy="0" ixz="0" iyy="0.009731" iyz="0" izz="0.004145"/></inertial>
    <visual><origin xyz="0 0 0.096"/><geometry><cylinder radius="0.06" length="0.1915"/></geometry><material name="kuka_orange"/></visual>
    <visual><geometry><sphere radius="0.065"/></geometry><material name="kuka_grey"/></visual>
  </link>
  <joint name="joint_3" type="revolute">
    <parent link="link_2"/><child link="link_3"/><origin xyz="0 0 0.1915"/><axis xyz="0 0 1"/>
    <limit lower="-2.967060" upper="2.967060" velocity="2.234021" effort="100"/>
  </joint>
  <link name="link_3">
    <inertial><origin xyz="0 -0.0233 0.1182"/><mass value="2.303"/>
      <inertia ixx="0.01407" ixy="0" ixz="0" iyy="0.01407" iyz="0" izz="0.004145"/></inertial>
    <visual><origin xyz="0 0 0.104"/><geometry><cylinder radius="0.06" length="0.2085"/></geometry><material name="kuka_orange"/></visual>
  </link>
  <joint name="joint_4" type="revolute">
    <parent link="link_3"/><child link="link_4"/><origin xyz="0 0 0.2085"/><axis xyz="0 -1 0"/>
    <limit lower="-2.094395" upper="2.094395" velocity="2.234021" effort="100"/>
  </joint>
  <link name="link_4">
    <inertial><origin xyz="0 0.0327 0.0737"/><mass value="2.303"/>
      <inertia ixx="0.009731" ixy="0" ixz="0" iyy="0.009731" iyz="0" izz="0.004145"/></inertial>
    <visual><origin xyz="0 0 0.096"/><geometry><cylinder radius="0.06" length="0.1915"/></geometry><material name="kuka_orange"/></visual>
    <visual><geometry><sphere radius="0.065"/></geometry><material name="kuka_grey"/></visual>
  </link>
  <joint name="joint_5" type="revolute">
    <parent link="link_4"/><child link="link_5"/><origin xyz="0 0 0.1915"/><axis xyz="0 0 1"/>
    <limit lower="-2.967060" upper="2.967060" velocity="3.560472" effort="100"/>
  </joint>
  <link name="link_5">
    <inertial><origin xyz="0 0.0208 0.0862"/><mass value="1.601"/>
      <inertia ixx="0.006547" ixy="0" ixz="0" iyy="0.006547" iyz="0" izz="0.002422"/></inertial>
    <visual><origin xyz="0 0 0.099"/><geometry><cylinder radius="0.055" length="0.1985"/></geometry><material name="kuka_orange"/></visual>
  </link>
  <joint name="joint_6" type="revolute">
    <parent link="link_5"/><child link="link_6"/><origin xyz="0 0 0.1985"/><axis xyz="0 1 0"/>
    <limit lower="-2.094395" upper="2.094395" velocity="3.211406" effort="38"/>
  </joint>
  <link name="link_6">
    <inertial><origin xyz="0 -0.0045 -0.0030"/><mass value="1.493"/>
      <inertia ixx="0.00215" ixy="0" ixz="0" iyy="0.00215" iyz="0" izz="0.00215"/></inertial>
    <visual><geometry><sphere radius="0.06"/></geometry><material name="kuka_grey"/></visual>
  </link>
  <joint name="joint_7" type="revolute">
    <parent link="link_6"/><child link="link_7"/><origin xyz="0 0 0.078"/><axis xyz="0 0 1"/>
    <limit lower="-2.967060" upper="2.967060" velocity="3.211406" effort="38"/>
  </joint>
  <link name="link_7">
    <inertial><origin xyz="0 0 -0.0158"/><mass value="0.109"/>
      <inertia ixx="4.72e-5" ixy="0" ixz="0" iyy="4.72e-5" iyz="0" izz="8.72e-5"/></inertial>
    <visual><origin xyz="0 0 -0.01"/><geometry><cylinder radius="0.04" length="0.02"/></geometry><material name="kuka_grey"/></visual>
  </link>
  <!-- Mounting flange (ISO 9409): the F/T sensor and tool attach here; z points out of the arm. -->
  <frame name="flange" link="link_7" xyz="0 0 0" rpy="0 0 0"/>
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
