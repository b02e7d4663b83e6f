<?xml version="1.0"?>
<!--
  A 7-joint arm with a two-finger gripper and a tool frame, written for armcontrol's tests.
  Kinematics: the joint placements of the Franka Emika Panda (its published modified-DH
  table: d1 = 0.333, d3 = 0.316, a4 = 0.0825, a5 = -0.0825, d5 = 0.384, a7 = 0.088,
  flange 0.107 m; twists of +-pi/2 written as rpy), the hand turned by -pi/4, the fingers
  prismatic (the second a mimic of the first), the tool centre point 0.1034 m beyond the hand.
  Inertial values: invented (uniform boxes, some with rotated inertial frames), not Franka's.
  <dynamics> carries attributes the URDF spec does not define (D, K), as such descriptions do.
-->
<robot name="arm7_gripper">
  <link name="base">
    <inertial>
      <origin xyz="-0.04 0 0.06" rpy="0 0 0"/>
      <mass value="0.63"/>
      <inertia ixx="0.002856" ixy="0" ixz="0" iyy="0.002856" iyz="0" izz="0.0042"/>
    </inertial>
  </link>
  <link name="link1">
    <inertial>
      <origin xyz="0.0035 -0.028 -0.07" rpy="0.3 0 0"/>
      <mass value="4.97"/>
      <inertia ixx="0.0405883" ixy="0" ixz="0" iyy="0.0384347" iyz="0" izz="0.0140817"/>
    </inertial>
  </link>
  <joint name="joint1" type="revolute">
    <parent link="base"/>
    <child link="link1"/>
    <origin xyz="0 0 0.333" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.8973" upper="2.8973" effort="87" velocity="2.175"/>
    <dynamics damping="0.25" friction="0.1" D="1" K="7000"/>
  </joint>
  <link name="link2">
    <inertial>
      <origin xyz="-0.003 -0.028 0.035" rpy="0 0 0"/>
      <mass value="0.65"/>
      <inertia ixx="0.00416542" ixy="0" ixz="0" iyy="0.00143542" iyz="0" izz="0.00404083"/>
    </inertial>
  </link>
  <joint name="joint2" type="revolute">
    <parent link="link1"/>
    <child link="link2"/>
    <origin xyz="0 0 0" rpy="-1.5707963267948966 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-1.7628" upper="1.7628" effort="87" velocity="2.175"/>
    <dynamics damping="0.3" friction="0.2" D="1" K="7000"/>
  </joint>
  <link name="link3">
    <inertial>
      <origin xyz="0.027 0.039 -0.066" rpy="0 0.2 -0.4"/>
      <mass value="3.23"/>
      <inertia ixx="0.0220717" ixy="0" ixz="0" iyy="0.0220717" iyz="0" izz="0.007752"/>
    </inertial>
  </link>
  <joint name="joint3" type="revolute">
    <parent link="link2"/>
    <child link="link3"/>
    <origin xyz="0 -0.316 0" rpy="1.5707963267948966 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.8973" upper="2.8973" effort="87" velocity="2.175"/>
    <dynamics damping="0.35" friction="0" D="1" K="7000"/>
  </joint>
  <link name="link4">
    <inertial>
      <origin xyz="-0.053 0.104 0.027" rpy="0 0 0"/>
      <mass value="3.59"/>
      <inertia ixx="0.02154" ixy="0" ixz="0" iyy="0.00936392" iyz="0" izz="0.0222879"/>
    </inertial>
  </link>
  <joint name="joint4" type="revolute">
    <parent link="link3"/>
    <child link="link4"/>
    <origin xyz="0.0825 0 0" rpy="1.5707963267948966 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3.0718" upper="-0.0698" effort="87" velocity="2.175"/>
    <dynamics damping="0.4" friction="0.1" D="1" K="7000"/>
  </joint>
  <link name="link5">
    <inertial>
      <origin xyz="-0.012 0.041 -0.038" rpy="0.5 -0.2 0.1"/>
      <mass value="1.23"/>
      <inertia ixx="0.010701" ixy="0" ixz="0" iyy="0.01025" iyz="0" izz="0.002501"/>
    </inertial>
  </link>
  <joint name="joint5" type="revolute">
    <parent link="link4"/>
    <child link="link5"/>
    <origin xyz="-0.0825 0.384 0" rpy="-1.5707963267948966 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.8973" upper="2.8973" effort="12" velocity="2.61"/>
    <dynamics damping="0.45" friction="0.2" D="1" K="7000"/>
  </joint>
  <link name="link6">
    <inertial>
      <origin xyz="0.06 -0.014 -0.01" rpy="0 0 0"/>
      <mass value="1.67"/>
      <inertia ixx="0.00278333" ixy="0" ixz="0" iyy="0.00495433" iyz="0" izz="0.00495433"/>
    </inertial>
  </link>
  <joint name="joint6" type="revolute">
    <parent link="link5"/>
    <child link="link6"/>
    <origin xyz="0 0 0" rpy="1.5707963267948966 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-0.0175" upper="3.7525" effort="12" velocity="2.61"/>
    <dynamics damping="0.5" friction="0" D="1" K="7000"/>
  </joint>
  <link name="link7">
    <inertial>
      <origin xyz="0.01 -0.004 0.061" rpy="0 0 0.3"/>
      <mass value="0.74"/>
      <inertia ixx="0.00111617" ixy="0" ixz="0" iyy="0.00111617" iyz="0" izz="0.00123333"/>
    </inertial>
  </link>
  <joint name="joint7" type="revolute">
    <parent link="link6"/>
    <child link="link7"/>
    <origin xyz="0.088 0 0" rpy="1.5707963267948966 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.8973" upper="2.8973" effort="12" velocity="2.61"/>
    <dynamics damping="0.55" friction="0.1" D="1" K="7000"/>
  </joint>
  <link name="flange"/>
  <joint name="joint8" type="fixed">
    <parent link="link7"/>
    <child link="flange"/>
    <origin xyz="0 0 0.107" rpy="0 0 0"/>
  </joint>
  <link name="hand">
    <inertial>
      <origin xyz="-0.01 0 0.03" rpy="0 0 0"/>
      <mass value="0.73"/>
      <inertia ixx="0.00265233" ixy="0" ixz="0" iyy="0.000438" iyz="0" izz="0.00265233"/>
    </inertial>
  </link>
  <joint name="hand_joint" type="fixed">
    <parent link="flange"/>
    <child link="hand"/>
    <origin xyz="0 0 0" rpy="0 0 -0.7853981633974483"/>
  </joint>
  <link name="finger_left">
    <inertial>
      <origin xyz="0 0.01 0.02" rpy="0 0 0"/>
      <mass value="0.015"/>
      <inertia ixx="3.625e-06" ixy="0" ixz="0" iyy="3.625e-06" iyz="0" izz="1e-06"/>
    </inertial>
  </link>
  <link name="finger_right">
    <inertial>
      <origin xyz="0 -0.01 0.02" rpy="0 0 0"/>
      <mass value="0.015"/>
      <inertia ixx="3.625e-06" ixy="0" ixz="0" iyy="3.625e-06" iyz="0" izz="1e-06"/>
    </inertial>
  </link>
  <joint name="finger_joint1" type="prismatic">
    <parent link="hand"/>
    <child link="finger_left"/>
    <origin xyz="0 0 0.0584" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="0.0" upper="0.04" effort="100" velocity="0.2"/>
    <dynamics damping="0.3"/>
  </joint>
  <joint name="finger_joint2" type="prismatic">
    <parent link="hand"/>
    <child link="finger_right"/>
    <origin xyz="0 0 0.0584" rpy="0 0 0"/>
    <axis xyz="0 -1 0"/>
    <limit lower="0.0" upper="0.04" effort="100" velocity="0.2"/>
    <dynamics damping="0.3"/>
    <mimic joint="finger_joint1"/>
  </joint>
  <link name="tcp"/>
  <joint name="tcp_joint" type="fixed">
    <parent link="hand"/>
    <child link="tcp"/>
    <origin xyz="0 0 0.1034" rpy="0 0 0.7853981633974483"/>
  </joint>
</robot>
