<?xml version="1.0"?>
<!--
  The paper's 3-DOF upper-limb model (Robotica 2022, "Robust Lyapunov-based motion control of a
  redundant upper limb cable-driven rehabilitation robot"), written so that its Lagrangian
  dynamics are exactly Appendix A1-A18 (corrected, see cdrr_pin/paper.py).

  Base = shoulder frame {0}: x forward (anterior), y left, z up; gravity along -z.
  phi1: shoulder abduction/adduction, about -x (phi1 > 0 abducts a right arm).
  phi2: shoulder flexion/extension, about the y axis rotated by phi1.
  phi3: elbow flexion/extension, parallel to phi2, l_a = 0.323 m along the upper arm.
  q = 0 points the arm straight up; phi2 = 180 deg hangs it down; phi3 = 360 deg is a straight elbow.
  Limits: Table II. Masses: Table I (m_f on the upper arm at l_a/2, m_h on the forearm at l_f/2,
  as the appendix implies). Inertias: slender rods m l^2/12 about the transverse axes, zero about
  the link axis (the paper gives none).
  Frames: "hand" = palm centre {3}, l_f + l_h/2 = 0.39 m from the elbow; "cable1".."cable4" =
  cable attachment points R_1..R_4 of Table I (R_1, R_2 from the shoulder on the upper arm,
  R_3, R_4 from the elbow on the forearm).
-->
<robot name="upper_limb_3dof">
  <link name="shoulder"/>
  <link name="shoulder_abduction"/>
  <link name="upper_arm">
    <inertial>
      <origin xyz="0 0 0.1615" rpy="0 0 0"/>
      <mass value="1.87"/>
      <inertia ixx="0.016257935833333334" ixy="0" ixz="0" iyy="0.016257935833333334" iyz="0" izz="0"/>
    </inertial>
  </link>
  <link name="forearm">
    <inertial>
      <origin xyz="0 0 0.145" rpy="0 0 0"/>
      <mass value="0.65"/>
      <inertia ixx="0.0045554166666666668" ixy="0" ixz="0" iyy="0.0045554166666666668" iyz="0" izz="0"/>
    </inertial>
  </link>
  <link name="hand"/>
  <link name="cable1"/>
  <link name="cable2"/>
  <link name="cable3"/>
  <link name="cable4"/>

  <joint name="phi1" type="revolute">
    <parent link="shoulder"/>
    <child link="shoulder_abduction"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="-1 0 0"/>
    <limit lower="-0.698131700797732" upper="1.74532925199433" effort="100" velocity="10"/>
  </joint>
  <joint name="phi2" type="revolute">
    <parent link="shoulder_abduction"/>
    <child link="upper_arm"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="0" upper="3.49065850398866" effort="100" velocity="10"/>
  </joint>
  <joint name="phi3" type="revolute">
    <parent link="upper_arm"/>
    <child link="forearm"/>
    <origin xyz="0 0 0.323" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="3.66519142918809" upper="6.28318530717959" effort="100" velocity="10"/>
  </joint>
  <joint name="hand_joint" type="fixed">
    <parent link="forearm"/>
    <child link="hand"/>
    <origin xyz="0 0 0.39" rpy="0 0 0"/>
  </joint>
  <joint name="cable1_joint" type="fixed">
    <parent link="upper_arm"/>
    <child link="cable1"/>
    <origin xyz="0 0 0.1" rpy="0 0 0"/>
  </joint>
  <joint name="cable2_joint" type="fixed">
    <parent link="upper_arm"/>
    <child link="cable2"/>
    <origin xyz="0 0 0.2" rpy="0 0 0"/>
  </joint>
  <joint name="cable3_joint" type="fixed">
    <parent link="forearm"/>
    <child link="cable3"/>
    <origin xyz="0 0 0.2" rpy="0 0 0"/>
  </joint>
  <joint name="cable4_joint" type="fixed">
    <parent link="forearm"/>
    <child link="cable4"/>
    <origin xyz="0 0 0.38" rpy="0 0 0"/>
  </joint>
</robot>
