<?xml version="1.0"?>
<!--
  puma560: the first three joints (waist, shoulder, elbow) of the Unimation PUMA 560, its wrist
  locked.

  Source: the standard Denavit-Hartenberg model of P. Corke's Robotics Toolbox (mdl_puma560),
  whose parameters are those of P. Corke and B. Armstrong-Helouvry, "A search for consensus
  among model parameters reported for the PUMA 560 robot", Proc. IEEE ICRA 1994, pp. 1608-1613,
  with the link masses and centres of mass of B. Armstrong, O. Khatib and J. Burdick, "The
  explicit dynamic model and inertial parameters of the PUMA 560 arm", Proc. IEEE ICRA 1986,
  pp. 510-518:

    i   theta_i  d_i [m]   a_i [m]   alpha_i   m_i [kg]  r_i [m] (in DH frame i)
    1   q1       0         0         +pi/2     0         (0, 0, 0)
    2   q2       0         0.4318    0         17.4      (-0.3638, 0.006, 0.2275)
    3   q3       0.15005   0.0203    -pi/2     4.8       (-0.0203, -0.0141, 0.070)
    4   q4       0.4318    0         +pi/2     0.82      (0, 0.019, 0)
    5   q5       0         0         -pi/2     0.34      (0, 0, 0)
    6   q6       0         0         0         0.09      (0, 0, 0.032)

  Principal inertias about the centres of mass, in DH frame i axes [kg m^2]: I1 = (-, 0.35, -),
  I2 = (0.13, 0.524, 0.539), I4 = (1.8e-3, 1.3e-3, 1.8e-3), I5 = (0.3e-3, 0.4e-3, 0.3e-3),
  I6 = (0.15e-3, 0.15e-3, 0.04e-3).

  URDF frames: link i's frame is DH frame i-1 turned by q_i about its z axis, so joint i+1's
  origin in it is xyz = (a_i, 0, d_i), rpy = (alpha_i, 0, 0), and link i's inertial origin is
  xyz = (a_i, 0, d_i) + Rx(alpha_i) r_i, rpy = (alpha_i, 0, 0). The base frame is DH frame 0:
  at the shoulder (the intersection of joint axes 1 and 2), z up, so gravity is along -z of the
  base. At q = 0 the arm is L-shaped: upper arm along +x, forearm up.

  Simplified:
  * Wrist: joints 4-6 are fixed (locked at q4 = q5 = q6 = 0): links 4-6 keep their published
    inertials and merge into link 3. The tip link is link6, whose origin is the wrist centre.
  * Link 1: Armstrong et al. give no mass (Corke: 0), only its inertia about the joint-1 axis,
    0.35 kg m^2. With its centre of mass on that axis its mass enters neither M(q) nor g(q),
    and only its moment about that axis enters M(q): 1 kg and an isotropic 0.35 kg m^2 here,
    because every link needs a positive mass and a positive-definite inertia.
  * Link 3: Armstrong et al.'s inertia (0.066, 0.066, 0.0125) about the centre of mass
    (0.0125 about the forearm axis). Corke's (0.066, 0.086, 0.0125) breaks the triangle
    inequality of principal moments (0.086 > 0.066 + 0.0125): no body has it.
  * Continuous joints: the loader ignores limits. The published ranges are q1 in [-160, 160]
    deg, q2 in [-45, 225] deg, q3 in [-225, 45] deg.
  * No motor inertia, gearing or friction; no geometry.
-->
<robot name="puma560">
  <link name="base_link"/>

  <joint name="joint1" type="continuous">
    <parent link="base_link"/>
    <child link="link1"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
  </joint>
  <link name="link1">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="1.0"/>
      <inertia ixx="0.35" ixy="0" ixz="0" iyy="0.35" iyz="0" izz="0.35"/>
    </inertial>
  </link>

  <joint name="joint2" type="continuous">
    <parent link="link1"/>
    <child link="link2"/>
    <origin xyz="0 0 0" rpy="1.5707963267948966 0 0"/>
    <axis xyz="0 0 1"/>
  </joint>
  <link name="link2">
    <inertial>
      <origin xyz="0.068 0.006 0.2275" rpy="0 0 0"/>
      <mass value="17.4"/>
      <inertia ixx="0.13" ixy="0" ixz="0" iyy="0.524" iyz="0" izz="0.539"/>
    </inertial>
  </link>

  <joint name="joint3" type="continuous">
    <parent link="link2"/>
    <child link="link3"/>
    <origin xyz="0.4318 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
  </joint>
  <link name="link3">
    <inertial>
      <origin xyz="0 0.070 0.16415" rpy="-1.5707963267948966 0 0"/>
      <mass value="4.8"/>
      <inertia ixx="0.066" ixy="0" ixz="0" iyy="0.066" iyz="0" izz="0.0125"/>
    </inertial>
  </link>

  <!-- The wrist, locked at q4 = q5 = q6 = 0. -->
  <joint name="joint4" type="fixed">
    <parent link="link3"/>
    <child link="link4"/>
    <origin xyz="0.0203 0 0.15005" rpy="-1.5707963267948966 0 0"/>
  </joint>
  <link name="link4">
    <inertial>
      <origin xyz="0 0 0.4508" rpy="1.5707963267948966 0 0"/>
      <mass value="0.82"/>
      <inertia ixx="1.8e-3" ixy="0" ixz="0" iyy="1.3e-3" iyz="0" izz="1.8e-3"/>
    </inertial>
  </link>

  <joint name="joint5" type="fixed">
    <parent link="link4"/>
    <child link="link5"/>
    <origin xyz="0 0 0.4318" rpy="1.5707963267948966 0 0"/>
  </joint>
  <link name="link5">
    <inertial>
      <origin xyz="0 0 0" rpy="-1.5707963267948966 0 0"/>
      <mass value="0.34"/>
      <inertia ixx="0.3e-3" ixy="0" ixz="0" iyy="0.4e-3" iyz="0" izz="0.3e-3"/>
    </inertial>
  </link>

  <joint name="joint6" type="fixed">
    <parent link="link5"/>
    <child link="link6"/>
    <origin xyz="0 0 0" rpy="-1.5707963267948966 0 0"/>
  </joint>
  <link name="link6">
    <inertial>
      <origin xyz="0 0 0.032" rpy="0 0 0"/>
      <mass value="0.09"/>
      <inertia ixx="0.15e-3" ixy="0" ixz="0" iyy="0.15e-3" iyz="0" izz="0.04e-3"/>
    </inertial>
  </link>
</robot>
