<?xml version="1.0"?>
<!--
  planar3: a redundant three-link planar arm, the paper's two-link arm (docs/model.md §1)
  stretched to three links. It moves in the horizontal x-y plane of its base: three revolute
  joints about z, so gravity does not act on the joints (load it with gravity [0, 0, 0], or
  any vector along z).

  Each link is a uniform rod of the paper's linear density: the paper's links are 4.5 m of
  1.5075 kg, 0.335 kg/m, so a 3.0 m link has m = 1.005 kg, its centre of mass at mid-link
  (1.5 m) and, about the vertical axis through it, the rod inertia m l^2 / 12 = 0.75375 kg m^2
  (docs/model.md eq. 7). A rod is thin: iyy = izz and ixx = izz / 1000, as
  SerialChain::planar_two_link gives the paper's arm, which satisfies the triangle inequality;
  motion about z sees izz alone.

  Simplified: no joint limits (continuous joints), no geometry. The `tool` link, attached by a
  fixed joint at the end of link 3, carries no mass: it marks the end-effector (the tip link).
  Reach: 9.0 m, the paper's arm's.
-->
<robot name="planar3">
  <link name="base_link"/>

  <joint name="joint1" type="continuous">
    <parent link="base_link"/>
    <child link="link1"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
  </joint>
  <link name="link1">
    <inertial>
      <origin xyz="1.5 0 0" rpy="0 0 0"/>
      <mass value="1.005"/>
      <inertia ixx="0.00075375" ixy="0" ixz="0" iyy="0.75375" iyz="0" izz="0.75375"/>
    </inertial>
  </link>

  <joint name="joint2" type="continuous">
    <parent link="link1"/>
    <child link="link2"/>
    <origin xyz="3.0 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
  </joint>
  <link name="link2">
    <inertial>
      <origin xyz="1.5 0 0" rpy="0 0 0"/>
      <mass value="1.005"/>
      <inertia ixx="0.00075375" ixy="0" ixz="0" iyy="0.75375" iyz="0" izz="0.75375"/>
    </inertial>
  </link>

  <joint name="joint3" type="continuous">
    <parent link="link2"/>
    <child link="link3"/>
    <origin xyz="3.0 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
  </joint>
  <link name="link3">
    <inertial>
      <origin xyz="1.5 0 0" rpy="0 0 0"/>
      <mass value="1.005"/>
      <inertia ixx="0.00075375" ixy="0" ixz="0" iyy="0.75375" iyz="0" izz="0.75375"/>
    </inertial>
  </link>

  <joint name="tool_joint" type="fixed">
    <parent link="link3"/>
    <child link="tool"/>
    <origin xyz="3.0 0 0" rpy="0 0 0"/>
  </joint>
  <link name="tool"/>
</robot>
