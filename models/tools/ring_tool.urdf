<?xml version="1.0"?>
<!--
  Buzz-Wire ring tool, welded to the arm's flange through the F/T sensor.

  Frames: the body frame is the sensor frame S (the sensor's measuring face, coincident with the flange).
  A stem runs 0.100 m along S z to the rim of a ring whose axis is S x; the ring's centre-line radius is
  0.0095 m and its tube radius 0.0015 m, so its inner radius is 0.008 m. Tool frame T ("tool_center")
  sits at the ring centre, p_ST = [0, 0, 0.1095] m, axes parallel to S: T x is the ring axis, along which
  the wire passes. Mass 0.30 kg (stem, handle and ring), centre of mass on the stem at 0.05 m.
-->
<robot name="ring_tool">
  <material name="steel"><color rgba="0.75 0.75 0.78 1.0"/></material>
  <material name="brass"><color rgba="0.85 0.65 0.2 1.0"/></material>
  <material name="handle_black"><color rgba="0.1 0.1 0.1 1.0"/></material>
  <link name="ring_tool">
    <inertial><origin xyz="0 0 0.05"/><mass value="0.30"/>
      <inertia ixx="3.0e-4" ixy="0" ixz="0" iyy="3.0e-4" iyz="0" izz="5.0e-5"/></inertial>
    <visual><origin xyz="0 0 0.015"/><geometry><cylinder radius="0.035" length="0.030"/></geometry><material name="steel"/></visual>
    <visual><origin xyz="0 0 0.065"/><geometry><cylinder radius="0.004" length="0.070"/></geometry><material name="steel"/></visual>
    <visual><origin xyz="0 0 0.050"/><geometry><cylinder radius="0.014" length="0.030"/></geometry><material name="handle_black"/></visual>
    <visual><origin xyz="0 0.000000 0.119000" rpy="-1.570796 0 0"/><geometry><cylinder radius="0.0015" length="0.00429"/></geometry><material name="brass"/></visual>
    <visual><origin xyz="0 0.003635 0.118277" rpy="-1.963495 0 0"/><geometry><cylinder radius="0.0015" length="0.00429"/></geometry><material name="brass"/></visual>
    <visual><origin xyz="0 0.006718 0.116218" rpy="-2.356194 0 0"/><geometry><cylinder radius="0.0015" length="0.00429"/></geometry><material name="brass"/></visual>
    <visual><origin xyz="0 0.008777 0.113135" rpy="-2.748894 0 0"/><geometry><cylinder radius="0.0015" length="0.00429"/></geometry><material name="brass"/></visual>
    <visual><origin xyz="0 0.009500 0.109500" rpy="-3.141593 0 0"/><geometry><cylinder radius="0.0015" length="0.00429"/></geometry><material name="brass"/></visual>
    <visual><origin xyz="0 0.008777 0.105865" rpy="-3.534292 0 0"/><geometry><cylinder radius="0.0015" length="0.00429"/></geometry><material name="brass"/></visual>
    <visual><origin xyz="0 0.006718 0.102782" rpy="-3.926991 0 0"/><geometry><cylinder radius="0.0015" length="0.00429"/></geometry><material name="brass"/></visual>
    <visual><origin xyz="0 0.003635 0.100723" rpy="-4.319690 0 0"/><geometry><cylinder radius="0.0015" length="0.00429"/></geometry><material name="brass"/></visual>
    <visual><origin xyz="0 0.000000 0.100000" rpy="-4.712389 0 0"/><geometry><cylinder radius="0.0015" length="0.00429"/></geometry><material name="brass"/></visual>
    <visual><origin xyz="0 -0.003635 0.100723" rpy="-5.105088 0 0"/><geometry><cylinder radius="0.0015" length="0.00429"/></geometry><material name="brass"/></visual>
    <visual><origin xyz="0 -0.006718 0.102782" rpy="-5.497787 0 0"/><geometry><cylinder radius="0.0015" length="0.00429"/></geometry><material name="brass"/></visual>
    <visual><origin xyz="0 -0.008777 0.105865" rpy="-5.890486 0 0"/><geometry><cylinder radius="0.0015" length="0.00429"/></geometry><material name="brass"/></visual>
    <visual><origin xyz="0 -0.009500 0.109500" rpy="-6.283185 0 0"/><geometry><cylinder radius="0.0015" length="0.00429"/></geometry><material name="brass"/></visual>
    <visual><origin xyz="0 -0.008777 0.113135" rpy="-6.675884 0 0"/><geometry><cylinder radius="0.0015" length="0.00429"/></geometry><material name="brass"/></visual>
    <visual><origin xyz="0 -0.006718 0.116218" rpy="-7.068583 0 0"/><geometry><cylinder radius="0.0015" length="0.00429"/></geometry><material name="brass"/></visual>
    <visual><origin xyz="0 -0.003635 0.118277" rpy="-7.461283 0 0"/><geometry><cylinder radius="0.0015" length="0.00429"/></geometry><material name="brass"/></visual>
  </link>
  <frame name="tool_center" link="ring_tool" xyz="0 0 0.1095" rpy="0 0 0"/>
</robot>
