<?xml version="1.0"?>
<!--
  A 7-DOF Schunk LWA3-like arm on a table, with a two-finger parallel gripper standing in for the SDH hand
  (seed 001, Section VI.A: the robot pinches objects between two fingers).

  Public figures: a 0.25 m base, segments of 0.408, 0.3165 and 0.1927 m, seven revolute joints about their own
  z axes alternating roll (odd, +-3.14 rad) and pitch (even, +-1.97 rad). At the zero configuration the arm
  points straight up. World frame: the table top is the plane z = 0, the arm's base stands at the origin.
  The tool centre point `tcp` lies between the fingertips; its z axis points out of the hand.
  Collision geometry is primitive (boxes, cylinders, spheres), kept short of the joints so that only
  adjacent links touch.
-->
<robot name="lwa3">
  <link name="world"/>

  <joint name="table_joint" type="fixed">
    <parent link="world"/>
    <child link="table"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
  </joint>
  <link name="table">
    <collision>
      <origin xyz="0.35 0 -0.02" rpy="0 0 0"/>
      <geometry><box size="1.4 1.4 0.04"/></geometry>
    </collision>
  </link>

  <joint name="base_joint" type="fixed">
    <parent link="table"/>
    <child link="base_link"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
  </joint>
  <link name="base_link">
    <collision>
      <origin xyz="0 0 0.115" rpy="0 0 0"/>
      <geometry><cylinder radius="0.07" length="0.23"/></geometry>
    </collision>
  </link>

  <!-- joint 1: roll, at the top of the 0.25 m base -->
  <joint name="arm_1_joint" type="revolute">
    <parent link="base_link"/>
    <child link="arm_1_link"/>
    <origin xyz="0 0 0.25" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3.14" upper="3.14" effort="100" velocity="1.2"/>
  </joint>
  <link name="arm_1_link">
    <collision>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><sphere radius="0.06"/></geometry>
    </collision>
  </link>

  <!-- joint 2: pitch (shoulder) -->
  <joint name="arm_2_joint" type="revolute">
    <parent link="arm_1_link"/>
    <child link="arm_2_link"/>
    <origin xyz="0 0 0" rpy="-1.5707963267948966 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-1.97" upper="1.97" effort="100" velocity="1.2"/>
  </joint>
  <link name="arm_2_link">
    <!-- upper arm: 0.408 m along -y of this frame -->
    <collision>
      <origin xyz="0 -0.204 0" rpy="1.5707963267948966 0 0"/>
      <geometry><cylinder radius="0.05" length="0.26"/></geometry>
    </collision>
  </link>

  <!-- joint 3: roll (upper arm) -->
  <joint name="arm_3_joint" type="revolute">
    <parent link="arm_2_link"/>
    <child link="arm_3_link"/>
    <origin xyz="0 -0.408 0" rpy="1.5707963267948966 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3.14" upper="3.14" effort="100" velocity="1.2"/>
  </joint>
  <link name="arm_3_link">
    <collision>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><sphere radius="0.055"/></geometry>
    </collision>
  </link>

  <!-- joint 4: pitch (elbow) -->
  <joint name="arm_4_joint" type="revolute">
    <parent link="arm_3_link"/>
    <child link="arm_4_link"/>
    <origin xyz="0 0 0" rpy="-1.5707963267948966 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-1.97" upper="1.97" effort="100" velocity="1.2"/>
  </joint>
  <link name="arm_4_link">
    <!-- forearm: 0.3165 m along -y of this frame -->
    <collision>
      <origin xyz="0 -0.158 0" rpy="1.5707963267948966 0 0"/>
      <geometry><cylinder radius="0.045" length="0.18"/></geometry>
    </collision>
  </link>

  <!-- joint 5: roll (forearm) -->
  <joint name="arm_5_joint" type="revolute">
    <parent link="arm_4_link"/>
    <child link="arm_5_link"/>
    <origin xyz="0 -0.3165 0" rpy="1.5707963267948966 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3.14" upper="3.14" effort="100" velocity="1.2"/>
  </joint>
  <link name="arm_5_link">
    <collision>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><sphere radius="0.05"/></geometry>
    </collision>
  </link>

  <!-- joint 6: pitch (wrist) -->
  <joint name="arm_6_joint" type="revolute">
    <parent link="arm_5_link"/>
    <child link="arm_6_link"/>
    <origin xyz="0 0 0" rpy="-1.5707963267948966 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-1.97" upper="1.97" effort="100" velocity="1.2"/>
  </joint>
  <link name="arm_6_link">
    <!-- wrist: 0.1927 m along -y of this frame to the flange -->
    <collision>
      <origin xyz="0 -0.1 0" rpy="1.5707963267948966 0 0"/>
      <geometry><cylinder radius="0.04" length="0.08"/></geometry>
    </collision>
  </link>

  <!-- joint 7: roll (flange) -->
  <joint name="arm_7_joint" type="revolute">
    <parent link="arm_6_link"/>
    <child link="arm_7_link"/>
    <origin xyz="0 -0.1927 0" rpy="1.5707963267948966 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3.14" upper="3.14" effort="100" velocity="1.2"/>
  </joint>
  <link name="arm_7_link">
    <collision>
      <origin xyz="0 0 0.015" rpy="0 0 0"/>
      <geometry><cylinder radius="0.04" length="0.03"/></geometry>
    </collision>
  </link>

  <!-- two-finger parallel gripper -->
  <joint name="palm_joint" type="fixed">
    <parent link="arm_7_link"/>
    <child link="palm"/>
    <origin xyz="0 0 0.03" rpy="0 0 0"/>
  </joint>
  <link name="palm">
    <collision>
      <origin xyz="0 0 0.02" rpy="0 0 0"/>
      <geometry><box size="0.05 0.13 0.04"/></geometry>
    </collision>
  </link>

  <!-- finger opening: each finger's inner face is 0.002 m beyond the joint value from the hand's mid-plane -->
  <joint name="finger_left_joint" type="prismatic">
    <parent link="palm"/>
    <child link="finger_left"/>
    <origin xyz="0 0 0.04" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="0.0" upper="0.045" effort="20" velocity="0.1"/>
  </joint>
  <link name="finger_left">
    <collision>
      <origin xyz="0 0.007 0.035" rpy="0 0 0"/>
      <geometry><box size="0.02 0.01 0.07"/></geometry>
    </collision>
  </link>

  <joint name="finger_right_joint" type="prismatic">
    <parent link="palm"/>
    <child link="finger_right"/>
    <origin xyz="0 0 0.04" rpy="0 0 0"/>
    <axis xyz="0 -1 0"/>
    <limit lower="0.0" upper="0.045" effort="20" velocity="0.1"/>
    <mimic joint="finger_left_joint" multiplier="1" offset="0"/>
  </joint>
  <link name="finger_right">
    <collision>
      <origin xyz="0 -0.007 0.035" rpy="0 0 0"/>
      <geometry><box size="0.02 0.01 0.07"/></geometry>
    </collision>
  </link>

  <joint name="tcp_joint" type="fixed">
    <parent link="palm"/>
    <child link="tcp"/>
    <origin xyz="0 0 0.095" rpy="0 0 0"/>
  </joint>
  <link name="tcp"/>
</robot>
