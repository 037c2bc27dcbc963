<?xml version="1.0"?>
<!--
  Baxter (Rethink Robotics), written for baxter_tutor from published facts only.
  Joint origins, axes, limits, effort, velocity, damping, masses and inertias follow
  RethinkRobotics/baxter_common release 1.2.0, baxter_description/urdf/baxter_base/
  baxter_base.urdf.xacro (xacro values: s1 effort 50, head_pan +-1.3963); the gripper
  follows rethink_ee_description's electric gripper. Geometry is ours: primitives only
  (boxes, cylinders, spheres). See docs/baxter-model.md.
  Frames: base = top of the pedestal, about 0.93 m above the floor; x forward, z up.
-->
<robot name="baxter">
  <material name="baxter_red"><color rgba="0.78 0.08 0.09 1"/></material>
  <material name="joint_black"><color rgba="0.12 0.12 0.13 1"/></material>
  <material name="dark_grey"><color rgba="0.25 0.25 0.27 1"/></material>
  <material name="torso_grey"><color rgba="0.55 0.56 0.58 1"/></material>
  <material name="light_grey"><color rgba="0.75 0.76 0.78 1"/></material>
  <material name="pedestal_dark"><color rgba="0.18 0.18 0.2 1"/></material>
  <material name="screen"><color rgba="0.93 0.93 0.88 1"/></material>
  <material name="eye"><color rgba="0.08 0.08 0.1 1"/></material>
  <material name="steel"><color rgba="0.65 0.66 0.68 1"/></material>
  <!-- empty root, at the top of the pedestal -->
  <link name="base">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.0001"/>
      <inertia ixx="1e-08" ixy="0" ixz="0" iyy="1e-08" iyz="0" izz="1e-08"/>
    </inertial>
  </link>
  <!-- torso: box of our choosing, mass/inertia as published -->
  <link name="torso">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="35.336455"/>
      <inertia ixx="1.849155" ixy="-0.000354" ixz="-0.154188" iyy="1.662671" iyz="0.003292" izz="0.802239"/>
    </inertial>
    <visual>
      <origin xyz="-0.045 0 0.22" rpy="0 0 0"/>
      <geometry><box size="0.30 0.32 0.50"/></geometry>
      <material name="torso_grey"/>
    </visual>
    <visual>
      <origin xyz="-0.22 0 0.18" rpy="0 0 0"/>
      <geometry><box size="0.14 0.26 0.40"/></geometry>
      <material name="dark_grey"/>
    </visual>
    <visual>
      <origin xyz="0.11 0 0.20" rpy="0 0 0"/>
      <geometry><box size="0.02 0.22 0.28"/></geometry>
      <material name="light_grey"/>
    </visual>
    <visual>
      <origin xyz="0.0 0 0.58" rpy="0 0 0"/>
      <geometry><cylinder length="0.22" radius="0.05"/></geometry>
      <material name="dark_grey"/>
    </visual>
    <collision>
      <origin xyz="-0.04 0 0.22" rpy="0 0 0"/>
      <geometry><box size="0.32 0.32 0.50"/></geometry>
    </collision>
    <collision>
      <origin xyz="-0.22 0 0.18" rpy="0 0 0"/>
      <geometry><box size="0.14 0.26 0.40"/></geometry>
    </collision>
  </link>
  <joint name="torso_t0" type="fixed">
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <parent link="base"/>
    <child link="torso"/>
  </joint>
  <!-- pedestal: column and feet down to the floor 0.93 m below base -->
  <link name="pedestal">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="60.864"/>
      <inertia ixx="5.0636" ixy="0" ixz="0.80200" iyy="6.0869" iyz="0" izz="4.9619"/>
    </inertial>
    <visual>
      <origin xyz="0 0 -0.02" rpy="0 0 0"/>
      <geometry><cylinder length="0.04" radius="0.16"/></geometry>
      <material name="pedestal_dark"/>
    </visual>
    <visual>
      <origin xyz="0 0 -0.44" rpy="0 0 0"/>
      <geometry><cylinder length="0.80" radius="0.11"/></geometry>
      <material name="pedestal_dark"/>
    </visual>
    <visual>
      <origin xyz="0 0 -0.885" rpy="0 0 0"/>
      <geometry><box size="0.76 0.10 0.05"/></geometry>
      <material name="pedestal_dark"/>
    </visual>
    <visual>
      <origin xyz="0 0 -0.885" rpy="0 0 0"/>
      <geometry><box size="0.10 0.76 0.05"/></geometry>
      <material name="pedestal_dark"/>
    </visual>
    <collision>
      <origin xyz="0 0 -0.42" rpy="0 0 0"/>
      <geometry><cylinder length="0.84" radius="0.16"/></geometry>
    </collision>
  </link>
  <joint name="pedestal_fixed" type="fixed">
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <parent link="torso"/>
    <child link="pedestal"/>
  </joint>
  <!-- head: pans about z; sonar ring on top -->
  <link name="head">
    <inertial>
      <origin xyz="0.05 0 0.07" rpy="0 0 0"/>
      <mass value="0.5"/>
      <inertia ixx="0.003" ixy="0" ixz="0" iyy="0.003" iyz="0" izz="0.004"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0.03" rpy="0 0 0"/>
      <geometry><cylinder length="0.06" radius="0.05"/></geometry>
      <material name="dark_grey"/>
    </visual>
    <visual>
      <origin xyz="0.085 0 0.07" rpy="0 0.30 0"/>
      <geometry><box size="0.05 0.34 0.22"/></geometry>
      <material name="joint_black"/>
    </visual>
    <visual>
      <origin xyz="0.035 0 0.131" rpy="0 0 0"/>
      <geometry><cylinder length="0.04" radius="0.075"/></geometry>
      <material name="dark_grey"/>
    </visual>
    <collision>
      <origin xyz="-0.02 0.04 0.064" rpy="0 0 0"/>
      <geometry><sphere radius="0.22"/></geometry>
    </collision>
    <collision>
      <origin xyz="-0.02 -0.04 0.064" rpy="0 0 0"/>
      <geometry><sphere radius="0.22"/></geometry>
    </collision>
  </link>
  <joint name="head_pan" type="revolute">
    <origin xyz="0.06 0 0.686" rpy="0 0 0"/>
    <parent link="torso"/>
    <child link="head"/>
    <axis xyz="0 0 1"/>
    <limit lower="-1.3963" upper="1.3963" effort="50000" velocity="10000"/>
    <dynamics damping="0.7" friction="0.0"/>
  </joint>
  <!-- the face display, 0.30 rad forward tilt -->
  <link name="screen">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.0001"/>
      <inertia ixx="1e-08" ixy="0" ixz="0" iyy="1e-08" iyz="0" izz="1e-08"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><box size="0.005 0.28 0.17"/></geometry>
      <material name="screen"/>
    </visual>
    <visual>
      <origin xyz="0.004 0.055 0.005" rpy="0 0 0"/>
      <geometry><box size="0.004 0.035 0.05"/></geometry>
      <material name="eye"/>
    </visual>
    <visual>
      <origin xyz="0.004 -0.055 0.005" rpy="0 0 0"/>
      <geometry><box size="0.004 0.035 0.05"/></geometry>
      <material name="eye"/>
    </visual>
    <visual>
      <origin xyz="0.004 0.055 0.05" rpy="0 0 0"/>
      <geometry><box size="0.004 0.05 0.008"/></geometry>
      <material name="eye"/>
    </visual>
    <visual>
      <origin xyz="0.004 -0.055 0.05" rpy="0 0 0"/>
      <geometry><box size="0.004 0.05 0.008"/></geometry>
      <material name="eye"/>
    </visual>
  </link>
  <joint name="display_joint" type="fixed">
    <origin xyz="0.1125 0 0.062" rpy="0 0.30 0"/>
    <parent link="head"/>
    <child link="screen"/>
  </joint>

  <!-- ============================ left arm ============================ -->
  <link name="left_arm_mount">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.0001"/>
      <inertia ixx="1e-08" ixy="0" ixz="0" iyy="1e-08" iyz="0" izz="1e-08"/>
    </inertial>
  </link>
  <joint name="left_torso_arm_mount" type="fixed">
    <origin xyz="0.024645 0.219645 0.118588" rpy="0 0 0.7854"/>
    <parent link="torso"/>
    <child link="left_arm_mount"/>
  </joint>
  <link name="left_upper_shoulder">
    <inertial>
      <origin xyz="0.01783 0.00086 0.19127" rpy="0 0 0"/>
      <mass value="5.70044"/>
      <inertia ixx="0.04709102262" ixy="0.00012787556" ixz="0.00614870039" iyy="0.03766976455" iyz="0.00078086899" izz="0.03595988478"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0.1361" rpy="0 0 0"/>
      <geometry><cylinder length="0.2722" radius="0.06"/></geometry>
      <material name="baxter_red"/>
    </visual>
    <visual>
      <origin xyz="0 0 0.015" rpy="0 0 0"/>
      <geometry><cylinder length="0.03" radius="0.065"/></geometry>
      <material name="joint_black"/>
    </visual>
    <collision>
      <origin xyz="0 0 0.1361" rpy="0 0 0"/>
      <geometry><cylinder length="0.2722" radius="0.06"/></geometry>
    </collision>
  </link>
  <joint name="left_s0" type="revolute">
    <origin xyz="0.055695 0 0.011038" rpy="0 0 0"/>
    <parent link="left_arm_mount"/>
    <child link="left_upper_shoulder"/>
    <axis xyz="0 0 1"/>
    <limit lower="-1.70167993878" upper="1.70167993878" effort="50.0" velocity="1.5"/>
    <dynamics damping="0.7" friction="0.0"/>
  </joint>
  <link name="left_lower_shoulder">
    <inertial>
      <origin xyz="0.06845 0.00269 -0.00529" rpy="0 0 0"/>
      <mass value="3.22698"/>
      <inertia ixx="0.01175209419" ixy="-0.00030096398" ixz="0.00207675762" iyy="0.0278859752" iyz="-0.00018821993" izz="0.02078749298"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><cylinder length="0.12" radius="0.06"/></geometry>
      <material name="joint_black"/>
    </visual>
    <collision>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><cylinder length="0.12" radius="0.06"/></geometry>
    </collision>
  </link>
  <joint name="left_s1" type="revolute">
    <origin xyz="0.069 0 0.27035" rpy="-1.57079632679 0 0"/>
    <parent link="left_upper_shoulder"/>
    <child link="left_lower_shoulder"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.147" upper="1.047" effort="50.0" velocity="1.5"/>
    <dynamics damping="0.7" friction="0.0"/>
  </joint>
  <link name="left_upper_elbow">
    <inertial>
      <origin xyz="-0.00276 0.00132 0.18086" rpy="0 0 0"/>
      <mass value="4.31272"/>
      <inertia ixx="0.02661733557" ixy="0.00029270634" ixz="0.00392189887" iyy="0.02844355207" iyz="0.0010838933" izz="0.01248008322"/>
    </inertial>
    <visual>
      <origin xyz="0 0 -0.0535" rpy="0 0 0"/>
      <geometry><cylinder length="0.107" radius="0.06"/></geometry>
      <material name="joint_black"/>
    </visual>
    <collision>
      <origin xyz="0 0 -0.0535" rpy="0 0 0"/>
      <geometry><cylinder length="0.107" radius="0.06"/></geometry>
    </collision>
  </link>
  <joint name="left_e0" type="revolute">
    <origin xyz="0.102 0 0" rpy="1.57079632679 0 1.57079632679"/>
    <parent link="left_lower_shoulder"/>
    <child link="left_upper_elbow"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3.05417993878" upper="3.05417993878" effort="50.0" velocity="1.5"/>
    <dynamics damping="0.7" friction="0.0"/>
  </joint>
  <!-- the upper-arm tube -->
  <link name="left_upper_elbow_visual">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.0001"/>
      <inertia ixx="1e-08" ixy="0" ixz="0" iyy="1e-08" iyz="0" izz="1e-08"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0.1365" rpy="0 0 0"/>
      <geometry><cylinder length="0.273" radius="0.06"/></geometry>
      <material name="baxter_red"/>
    </visual>
    <collision>
      <origin xyz="0 0 0.1365" rpy="0 0 0"/>
      <geometry><cylinder length="0.273" radius="0.06"/></geometry>
    </collision>
  </link>
  <joint name="left_e0_fixed" type="fixed">
    <origin xyz="0.107 0 0" rpy="1.57079632679 0 1.57079632679"/>
    <parent link="left_lower_shoulder"/>
    <child link="left_upper_elbow_visual"/>
  </joint>
  <link name="left_lower_elbow">
    <inertial>
      <origin xyz="0.02611 0.00159 -0.01117" rpy="0 0 0"/>
      <mass value="2.07206"/>
      <inertia ixx="0.00711582686" ixy="0.00036036173" ixz="0.0007459496" iyy="0.01318227876" iyz="-0.00019663418" izz="0.00926852064"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><cylinder length="0.10" radius="0.06"/></geometry>
      <material name="joint_black"/>
    </visual>
    <collision>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><cylinder length="0.10" radius="0.06"/></geometry>
    </collision>
  </link>
  <joint name="left_e1" type="revolute">
    <origin xyz="0.069 0 0.26242" rpy="-1.57079632679 -1.57079632679 0"/>
    <parent link="left_upper_elbow"/>
    <child link="left_lower_elbow"/>
    <axis xyz="0 0 1"/>
    <limit lower="-0.05" upper="2.618" effort="50.0" velocity="1.5"/>
    <dynamics damping="0.7" friction="0.0"/>
  </joint>
  <link name="left_upper_forearm">
    <inertial>
      <origin xyz="-0.00168 0.0046 0.13952" rpy="0 0 0"/>
      <mass value="2.24665"/>
      <inertia ixx="0.01667742825" ixy="0.00018403705" ixz="0.00018657629" iyy="0.01675457264" iyz="-0.00064732352" izz="0.0037463115"/>
    </inertial>
    <visual>
      <origin xyz="0 0 -0.044" rpy="0 0 0"/>
      <geometry><cylinder length="0.088" radius="0.06"/></geometry>
      <material name="joint_black"/>
    </visual>
    <collision>
      <origin xyz="0 0 -0.044" rpy="0 0 0"/>
      <geometry><cylinder length="0.088" radius="0.06"/></geometry>
    </collision>
  </link>
  <joint name="left_w0" type="revolute">
    <origin xyz="0.10359 0 0" rpy="1.57079632679 0 1.57079632679"/>
    <parent link="left_lower_elbow"/>
    <child link="left_upper_forearm"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3.059" upper="3.059" effort="15.0" velocity="4.0"/>
    <dynamics damping="0.7" friction="0.0"/>
  </joint>
  <!-- the forearm tube -->
  <link name="left_upper_forearm_visual">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.0001"/>
      <inertia ixx="1e-08" ixy="0" ixz="0" iyy="1e-08" iyz="0" izz="1e-08"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0.136" rpy="0 0 0"/>
      <geometry><cylinder length="0.272" radius="0.06"/></geometry>
      <material name="baxter_red"/>
    </visual>
    <collision>
      <origin xyz="0 0 0.136" rpy="0 0 0"/>
      <geometry><cylinder length="0.272" radius="0.06"/></geometry>
    </collision>
  </link>
  <joint name="left_w0_fixed" type="fixed">
    <origin xyz="0.088 0 0" rpy="1.57079632679 0 1.57079632679"/>
    <parent link="left_lower_elbow"/>
    <child link="left_upper_forearm_visual"/>
  </joint>
  <!-- the navigator (buttons) on the forearm -->
  <link name="left_arm_itb">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.0001"/>
      <inertia ixx="1e-08" ixy="0" ixz="0" iyy="1e-08" iyz="0" izz="1e-08"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0.003" rpy="0 0 0"/>
      <geometry><cylinder length="0.012" radius="0.03"/></geometry>
      <material name="light_grey"/>
    </visual>
  </link>
  <joint name="left_w0_to_itb_fixed" type="fixed">
    <origin xyz="-0.0565 0 0.12" rpy="-1.57079632679 0 1.57079632679"/>
    <parent link="left_upper_forearm"/>
    <child link="left_arm_itb"/>
  </joint>
  <link name="left_lower_forearm">
    <inertial>
      <origin xyz="0.06041 0.00697 0.006" rpy="0 0 0"/>
      <mass value="1.60979"/>
      <inertia ixx="0.00387607152" ixy="-0.00044384784" ixz="-0.00021115038" iyy="0.00700537914" iyz="0.00015348067" izz="0.0055275524"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><cylinder length="0.10" radius="0.06"/></geometry>
      <material name="joint_black"/>
    </visual>
    <collision>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><cylinder length="0.10" radius="0.06"/></geometry>
    </collision>
  </link>
  <joint name="left_w1" type="revolute">
    <origin xyz="0.01 0 0.2707" rpy="-1.57079632679 -1.57079632679 0"/>
    <parent link="left_upper_forearm"/>
    <child link="left_lower_forearm"/>
    <axis xyz="0 0 1"/>
    <limit lower="-1.57079632679" upper="2.094" effort="15.0" velocity="4.0"/>
    <dynamics damping="0.7" friction="0.0"/>
  </joint>
  <link name="left_wrist">
    <inertial>
      <origin xyz="0.00198 0.00125 0.01855" rpy="0 0 0"/>
      <mass value="0.35093"/>
      <inertia ixx="0.00025289155" ixy="0.00000575311" ixz="-0.00000159345" iyy="0.0002688601" iyz="-0.00000519818" izz="0.0003074118"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><cylinder length="0.165" radius="0.06"/></geometry>
      <material name="joint_black"/>
    </visual>
    <collision>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><cylinder length="0.165" radius="0.06"/></geometry>
    </collision>
  </link>
  <joint name="left_w2" type="revolute">
    <origin xyz="0.115975 0 0" rpy="1.57079632679 0 1.57079632679"/>
    <parent link="left_lower_forearm"/>
    <child link="left_wrist"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3.059" upper="3.059" effort="15.0" velocity="4.0"/>
    <dynamics damping="0.7" friction="0.0"/>
  </joint>
  <link name="left_hand">
    <inertial>
      <origin xyz="0.01093 0.00042 -0.01532" rpy="0 0 0"/>
      <mass value="0.19125"/>
      <inertia ixx="0.00017588" ixy="0.00000147073" ixz="0.0000243633" iyy="0.00021166377" iyz="0.00000172689" izz="0.00023745397"/>
    </inertial>
    <visual>
      <origin xyz="0 0 -0.0232" rpy="0 0 0"/>
      <geometry><cylinder length="0.0464" radius="0.04"/></geometry>
      <material name="dark_grey"/>
    </visual>
    <collision>
      <origin xyz="0 0 -0.0232" rpy="0 0 0"/>
      <geometry><cylinder length="0.0464" radius="0.04"/></geometry>
    </collision>
  </link>
  <joint name="left_hand" type="fixed">
    <origin xyz="0 0 0.11355" rpy="0 0 0"/>
    <parent link="left_wrist"/>
    <child link="left_hand"/>
  </joint>
  <link name="left_hand_camera">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.0001"/>
      <inertia ixx="1e-08" ixy="0" ixz="0" iyy="1e-08" iyz="0" izz="1e-08"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0.004" rpy="0 0 0"/>
      <geometry><box size="0.012 0.02 0.01"/></geometry>
      <material name="eye"/>
    </visual>
  </link>
  <joint name="left_hand_camera" type="fixed">
    <origin xyz="0.03825 0.012 0.015355" rpy="0 0 -1.57079633"/>
    <parent link="left_hand"/>
    <child link="left_hand_camera"/>
  </joint>
  <link name="left_hand_range">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.0001"/>
      <inertia ixx="1e-08" ixy="0" ixz="0" iyy="1e-08" iyz="0" izz="1e-08"/>
    </inertial>
  </link>
  <joint name="left_hand_range" type="fixed">
    <origin xyz="0.032 -0.020245 0.0288" rpy="0 -1.5708 -1.5708"/>
    <parent link="left_hand"/>
    <child link="left_hand_range"/>
  </joint>
  <link name="left_hand_accelerometer">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.0001"/>
      <inertia ixx="1e-08" ixy="0" ixz="0" iyy="1e-08" iyz="0" izz="1e-08"/>
    </inertial>
  </link>
  <joint name="left_hand_accelerometer" type="fixed">
    <origin xyz="0.00198 0.000133 -0.0146" rpy="0 0 0"/>
    <parent link="left_hand"/>
    <child link="left_hand_accelerometer"/>
  </joint>
  <!-- two-finger electric gripper; fingers slide along y -->
  <link name="left_gripper_base">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.3"/>
      <inertia ixx="1e-04" ixy="0" ixz="0" iyy="1e-04" iyz="0" izz="1e-04"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0.0" rpy="0 0 0"/>
      <geometry><box size="0.05 0.10 0.04"/></geometry>
      <material name="joint_black"/>
    </visual>
    <collision>
      <origin xyz="0 0 0" rpy="1.57079632679 0 0"/>
      <geometry><cylinder length="0.1" radius="0.029"/></geometry>
    </collision>
  </link>
  <joint name="left_gripper_base" type="fixed">
    <origin xyz="0 0 0.025" rpy="0 0 0"/>
    <parent link="left_hand"/>
    <child link="left_gripper_base"/>
  </joint>
  <link name="left_gripper_l_finger">
    <inertial>
      <origin xyz="0 0 0.045" rpy="0 0 0"/>
      <mass value="0.02"/>
      <inertia ixx="1e-05" ixy="0" ixz="0" iyy="1e-05" iyz="0" izz="1e-06"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0.045" rpy="0 0 0"/>
      <geometry><box size="0.02 0.012 0.09"/></geometry>
      <material name="steel"/>
    </visual>
    <collision>
      <origin xyz="0 0 0.045" rpy="0 0 0"/>
      <geometry><box size="0.02 0.012 0.09"/></geometry>
    </collision>
  </link>
  <joint name="left_gripper_l_finger_joint" type="prismatic">
    <origin xyz="0 0.012 0.02" rpy="0 0 0"/>
    <parent link="left_gripper_base"/>
    <child link="left_gripper_l_finger"/>
    <axis xyz="0 1 0"/>
    <limit lower="0.0" upper="0.020833" effort="20" velocity="5"/>
  </joint>
  <link name="left_gripper_r_finger">
    <inertial>
      <origin xyz="0 0 0.045" rpy="0 0 0"/>
      <mass value="0.02"/>
      <inertia ixx="1e-05" ixy="0" ixz="0" iyy="1e-05" iyz="0" izz="1e-06"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0.045" rpy="0 0 0"/>
      <geometry><box size="0.02 0.012 0.09"/></geometry>
      <material name="steel"/>
    </visual>
    <collision>
      <origin xyz="0 0 0.045" rpy="0 0 0"/>
      <geometry><box size="0.02 0.012 0.09"/></geometry>
    </collision>
  </link>
  <joint name="left_gripper_r_finger_joint" type="prismatic">
    <origin xyz="0 -0.012 0.02" rpy="0 0 0"/>
    <parent link="left_gripper_base"/>
    <child link="left_gripper_r_finger"/>
    <axis xyz="0 1 0"/>
    <limit lower="-0.020833" upper="0.0" effort="20" velocity="5"/>
  </joint>
  <!-- gripper endpoint: finger length 0.09 + 0.02 -->
  <link name="left_gripper">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.0001"/>
      <inertia ixx="1e-08" ixy="0" ixz="0" iyy="1e-08" iyz="0" izz="1e-08"/>
    </inertial>
  </link>
  <joint name="left_endpoint" type="fixed">
    <origin xyz="0 0 0.11" rpy="0 0 0"/>
    <parent link="left_gripper_base"/>
    <child link="left_gripper"/>
  </joint>
  <link name="left_torso_itb">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.0001"/>
      <inertia ixx="1e-08" ixy="0" ixz="0" iyy="1e-08" iyz="0" izz="1e-08"/>
    </inertial>
    <visual>
      <origin xyz="0 0 -0.004" rpy="0 0 0"/>
      <geometry><cylinder length="0.012" radius="0.035"/></geometry>
      <material name="light_grey"/>
    </visual>
  </link>
  <joint name="left_torso_itb_fixed" type="fixed">
    <origin xyz="-0.08897 0.15593 0.389125" rpy="-1.5708 3.1415 0"/>
    <parent link="torso"/>
    <child link="left_torso_itb"/>
  </joint>

  <!-- ============================ right arm ============================ -->
  <link name="right_arm_mount">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.0001"/>
      <inertia ixx="1e-08" ixy="0" ixz="0" iyy="1e-08" iyz="0" izz="1e-08"/>
    </inertial>
  </link>
  <joint name="right_torso_arm_mount" type="fixed">
    <origin xyz="0.024645 -0.219645 0.118588" rpy="0 0 -0.7854"/>
    <parent link="torso"/>
    <child link="right_arm_mount"/>
  </joint>
  <link name="right_upper_shoulder">
    <inertial>
      <origin xyz="0.01783 0.00086 0.19127" rpy="0 0 0"/>
      <mass value="5.70044"/>
      <inertia ixx="0.04709102262" ixy="0.00012787556" ixz="0.00614870039" iyy="0.03766976455" iyz="0.00078086899" izz="0.03595988478"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0.1361" rpy="0 0 0"/>
      <geometry><cylinder length="0.2722" radius="0.06"/></geometry>
      <material name="baxter_red"/>
    </visual>
    <visual>
      <origin xyz="0 0 0.015" rpy="0 0 0"/>
      <geometry><cylinder length="0.03" radius="0.065"/></geometry>
      <material name="joint_black"/>
    </visual>
    <collision>
      <origin xyz="0 0 0.1361" rpy="0 0 0"/>
      <geometry><cylinder length="0.2722" radius="0.06"/></geometry>
    </collision>
  </link>
  <joint name="right_s0" type="revolute">
    <origin xyz="0.055695 0 0.011038" rpy="0 0 0"/>
    <parent link="right_arm_mount"/>
    <child link="right_upper_shoulder"/>
    <axis xyz="0 0 1"/>
    <limit lower="-1.70167993878" upper="1.70167993878" effort="50.0" velocity="1.5"/>
    <dynamics damping="0.7" friction="0.0"/>
  </joint>
  <link name="right_lower_shoulder">
    <inertial>
      <origin xyz="0.06845 0.00269 -0.00529" rpy="0 0 0"/>
      <mass value="3.22698"/>
      <inertia ixx="0.01175209419" ixy="-0.00030096398" ixz="0.00207675762" iyy="0.0278859752" iyz="-0.00018821993" izz="0.02078749298"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><cylinder length="0.12" radius="0.06"/></geometry>
      <material name="joint_black"/>
    </visual>
    <collision>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><cylinder length="0.12" radius="0.06"/></geometry>
    </collision>
  </link>
  <joint name="right_s1" type="revolute">
    <origin xyz="0.069 0 0.27035" rpy="-1.57079632679 0 0"/>
    <parent link="right_upper_shoulder"/>
    <child link="right_lower_shoulder"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.147" upper="1.047" effort="50.0" velocity="1.5"/>
    <dynamics damping="0.7" friction="0.0"/>
  </joint>
  <link name="right_upper_elbow">
    <inertial>
      <origin xyz="-0.00276 0.00132 0.18086" rpy="0 0 0"/>
      <mass value="4.31272"/>
      <inertia ixx="0.02661733557" ixy="0.00029270634" ixz="0.00392189887" iyy="0.02844355207" iyz="0.0010838933" izz="0.01248008322"/>
    </inertial>
    <visual>
      <origin xyz="0 0 -0.0535" rpy="0 0 0"/>
      <geometry><cylinder length="0.107" radius="0.06"/></geometry>
      <material name="joint_black"/>
    </visual>
    <collision>
      <origin xyz="0 0 -0.0535" rpy="0 0 0"/>
      <geometry><cylinder length="0.107" radius="0.06"/></geometry>
    </collision>
  </link>
  <joint name="right_e0" type="revolute">
    <origin xyz="0.102 0 0" rpy="1.57079632679 0 1.57079632679"/>
    <parent link="right_lower_shoulder"/>
    <child link="right_upper_elbow"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3.05417993878" upper="3.05417993878" effort="50.0" velocity="1.5"/>
    <dynamics damping="0.7" friction="0.0"/>
  </joint>
  <!-- the upper-arm tube -->
  <link name="right_upper_elbow_visual">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.0001"/>
      <inertia ixx="1e-08" ixy="0" ixz="0" iyy="1e-08" iyz="0" izz="1e-08"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0.1365" rpy="0 0 0"/>
      <geometry><cylinder length="0.273" radius="0.06"/></geometry>
      <material name="baxter_red"/>
    </visual>
    <collision>
      <origin xyz="0 0 0.1365" rpy="0 0 0"/>
      <geometry><cylinder length="0.273" radius="0.06"/></geometry>
    </collision>
  </link>
  <joint name="right_e0_fixed" type="fixed">
    <origin xyz="0.107 0 0" rpy="1.57079632679 0 1.57079632679"/>
    <parent link="right_lower_shoulder"/>
    <child link="right_upper_elbow_visual"/>
  </joint>
  <link name="right_lower_elbow">
    <inertial>
      <origin xyz="0.02611 0.00159 -0.01117" rpy="0 0 0"/>
      <mass value="2.07206"/>
      <inertia ixx="0.00711582686" ixy="0.00036036173" ixz="0.0007459496" iyy="0.01318227876" iyz="-0.00019663418" izz="0.00926852064"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><cylinder length="0.10" radius="0.06"/></geometry>
      <material name="joint_black"/>
    </visual>
    <collision>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><cylinder length="0.10" radius="0.06"/></geometry>
    </collision>
  </link>
  <joint name="right_e1" type="revolute">
    <origin xyz="0.069 0 0.26242" rpy="-1.57079632679 -1.57079632679 0"/>
    <parent link="right_upper_elbow"/>
    <child link="right_lower_elbow"/>
    <axis xyz="0 0 1"/>
    <limit lower="-0.05" upper="2.618" effort="50.0" velocity="1.5"/>
    <dynamics damping="0.7" friction="0.0"/>
  </joint>
  <link name="right_upper_forearm">
    <inertial>
      <origin xyz="-0.00168 0.0046 0.13952" rpy="0 0 0"/>
      <mass value="2.24665"/>
      <inertia ixx="0.01667742825" ixy="0.00018403705" ixz="0.00018657629" iyy="0.01675457264" iyz="-0.00064732352" izz="0.0037463115"/>
    </inertial>
    <visual>
      <origin xyz="0 0 -0.044" rpy="0 0 0"/>
      <geometry><cylinder length="0.088" radius="0.06"/></geometry>
      <material name="joint_black"/>
    </visual>
    <collision>
      <origin xyz="0 0 -0.044" rpy="0 0 0"/>
      <geometry><cylinder length="0.088" radius="0.06"/></geometry>
    </collision>
  </link>
  <joint name="right_w0" type="revolute">
    <origin xyz="0.10359 0 0" rpy="1.57079632679 0 1.57079632679"/>
    <parent link="right_lower_elbow"/>
    <child link="right_upper_forearm"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3.059" upper="3.059" effort="15.0" velocity="4.0"/>
    <dynamics damping="0.7" friction="0.0"/>
  </joint>
  <!-- the forearm tube -->
  <link name="right_upper_forearm_visual">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.0001"/>
      <inertia ixx="1e-08" ixy="0" ixz="0" iyy="1e-08" iyz="0" izz="1e-08"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0.136" rpy="0 0 0"/>
      <geometry><cylinder length="0.272" radius="0.06"/></geometry>
      <material name="baxter_red"/>
    </visual>
    <collision>
      <origin xyz="0 0 0.136" rpy="0 0 0"/>
      <geometry><cylinder length="0.272" radius="0.06"/></geometry>
    </collision>
  </link>
  <joint name="right_w0_fixed" type="fixed">
    <origin xyz="0.088 0 0" rpy="1.57079632679 0 1.57079632679"/>
    <parent link="right_lower_elbow"/>
    <child link="right_upper_forearm_visual"/>
  </joint>
  <!-- the navigator (buttons) on the forearm -->
  <link name="right_arm_itb">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.0001"/>
      <inertia ixx="1e-08" ixy="0" ixz="0" iyy="1e-08" iyz="0" izz="1e-08"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0.003" rpy="0 0 0"/>
      <geometry><cylinder length="0.012" radius="0.03"/></geometry>
      <material name="light_grey"/>
    </visual>
  </link>
  <joint name="right_w0_to_itb_fixed" type="fixed">
    <origin xyz="-0.0565 0 0.12" rpy="-1.57079632679 0 1.57079632679"/>
    <parent link="right_upper_forearm"/>
    <child link="right_arm_itb"/>
  </joint>
  <link name="right_lower_forearm">
    <inertial>
      <origin xyz="0.06041 0.00697 0.006" rpy="0 0 0"/>
      <mass value="1.60979"/>
      <inertia ixx="0.00387607152" ixy="-0.00044384784" ixz="-0.00021115038" iyy="0.00700537914" iyz="0.00015348067" izz="0.0055275524"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><cylinder length="0.10" radius="0.06"/></geometry>
      <material name="joint_black"/>
    </visual>
    <collision>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><cylinder length="0.10" radius="0.06"/></geometry>
    </collision>
  </link>
  <joint name="right_w1" type="revolute">
    <origin xyz="0.01 0 0.2707" rpy="-1.57079632679 -1.57079632679 0"/>
    <parent link="right_upper_forearm"/>
    <child link="right_lower_forearm"/>
    <axis xyz="0 0 1"/>
    <limit lower="-1.57079632679" upper="2.094" effort="15.0" velocity="4.0"/>
    <dynamics damping="0.7" friction="0.0"/>
  </joint>
  <link name="right_wrist">
    <inertial>
      <origin xyz="0.00198 0.00125 0.01855" rpy="0 0 0"/>
      <mass value="0.35093"/>
      <inertia ixx="0.00025289155" ixy="0.00000575311" ixz="-0.00000159345" iyy="0.0002688601" iyz="-0.00000519818" izz="0.0003074118"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><cylinder length="0.165" radius="0.06"/></geometry>
      <material name="joint_black"/>
    </visual>
    <collision>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><cylinder length="0.165" radius="0.06"/></geometry>
    </collision>
  </link>
  <joint name="right_w2" type="revolute">
    <origin xyz="0.115975 0 0" rpy="1.57079632679 0 1.57079632679"/>
    <parent link="right_lower_forearm"/>
    <child link="right_wrist"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3.059" upper="3.059" effort="15.0" velocity="4.0"/>
    <dynamics damping="0.7" friction="0.0"/>
  </joint>
  <link name="right_hand">
    <inertial>
      <origin xyz="0.01093 0.00042 -0.01532" rpy="0 0 0"/>
      <mass value="0.19125"/>
      <inertia ixx="0.00017588" ixy="0.00000147073" ixz="0.0000243633" iyy="0.00021166377" iyz="0.00000172689" izz="0.00023745397"/>
    </inertial>
    <visual>
      <origin xyz="0 0 -0.0232" rpy="0 0 0"/>
      <geometry><cylinder length="0.0464" radius="0.04"/></geometry>
      <material name="dark_grey"/>
    </visual>
    <collision>
      <origin xyz="0 0 -0.0232" rpy="0 0 0"/>
      <geometry><cylinder length="0.0464" radius="0.04"/></geometry>
    </collision>
  </link>
  <joint name="right_hand" type="fixed">
    <origin xyz="0 0 0.11355" rpy="0 0 0"/>
    <parent link="right_wrist"/>
    <child link="right_hand"/>
  </joint>
  <link name="right_hand_camera">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.0001"/>
      <inertia ixx="1e-08" ixy="0" ixz="0" iyy="1e-08" iyz="0" izz="1e-08"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0.004" rpy="0 0 0"/>
      <geometry><box size="0.012 0.02 0.01"/></geometry>
      <material name="eye"/>
    </visual>
  </link>
  <joint name="right_hand_camera" type="fixed">
    <origin xyz="0.03825 0.012 0.015355" rpy="0 0 -1.57079633"/>
    <parent link="right_hand"/>
    <child link="right_hand_camera"/>
  </joint>
  <link name="right_hand_range">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.0001"/>
      <inertia ixx="1e-08" ixy="0" ixz="0" iyy="1e-08" iyz="0" izz="1e-08"/>
    </inertial>
  </link>
  <joint name="right_hand_range" type="fixed">
    <origin xyz="0.032 -0.020245 0.0288" rpy="0 -1.5708 -1.5708"/>
    <parent link="right_hand"/>
    <child link="right_hand_range"/>
  </joint>
  <link name="right_hand_accelerometer">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.0001"/>
      <inertia ixx="1e-08" ixy="0" ixz="0" iyy="1e-08" iyz="0" izz="1e-08"/>
    </inertial>
  </link>
  <joint name="right_hand_accelerometer" type="fixed">
    <origin xyz="0.00198 0.000133 -0.0146" rpy="0 0 0"/>
    <parent link="right_hand"/>
    <child link="right_hand_accelerometer"/>
  </joint>
  <!-- two-finger electric gripper; fingers slide along y -->
  <link name="right_gripper_base">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.3"/>
      <inertia ixx="1e-04" ixy="0" ixz="0" iyy="1e-04" iyz="0" izz="1e-04"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0.0" rpy="0 0 0"/>
      <geometry><box size="0.05 0.10 0.04"/></geometry>
      <material name="joint_black"/>
    </visual>
    <collision>
      <origin xyz="0 0 0" rpy="1.57079632679 0 0"/>
      <geometry><cylinder length="0.1" radius="0.029"/></geometry>
    </collision>
  </link>
  <joint name="right_gripper_base" type="fixed">
    <origin xyz="0 0 0.025" rpy="0 0 0"/>
    <parent link="right_hand"/>
    <child link="right_gripper_base"/>
  </joint>
  <link name="right_gripper_l_finger">
    <inertial>
      <origin xyz="0 0 0.045" rpy="0 0 0"/>
      <mass value="0.02"/>
      <inertia ixx="1e-05" ixy="0" ixz="0" iyy="1e-05" iyz="0" izz="1e-06"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0.045" rpy="0 0 0"/>
      <geometry><box size="0.02 0.012 0.09"/></geometry>
      <material name="steel"/>
    </visual>
    <collision>
      <origin xyz="0 0 0.045" rpy="0 0 0"/>
      <geometry><box size="0.02 0.012 0.09"/></geometry>
    </collision>
  </link>
  <joint name="right_gripper_l_finger_joint" type="prismatic">
    <origin xyz="0 0.012 0.02" rpy="0 0 0"/>
    <parent link="right_gripper_base"/>
    <child link="right_gripper_l_finger"/>
    <axis xyz="0 1 0"/>
    <limit lower="0.0" upper="0.020833" effort="20" velocity="5"/>
  </joint>
  <link name="right_gripper_r_finger">
    <inertial>
      <origin xyz="0 0 0.045" rpy="0 0 0"/>
      <mass value="0.02"/>
      <inertia ixx="1e-05" ixy="0" ixz="0" iyy="1e-05" iyz="0" izz="1e-06"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0.045" rpy="0 0 0"/>
      <geometry><box size="0.02 0.012 0.09"/></geometry>
      <material name="steel"/>
    </visual>
    <collision>
      <origin xyz="0 0 0.045" rpy="0 0 0"/>
      <geometry><box size="0.02 0.012 0.09"/></geometry>
    </collision>
  </link>
  <joint name="right_gripper_r_finger_joint" type="prismatic">
    <origin xyz="0 -0.012 0.02" rpy="0 0 0"/>
    <parent link="right_gripper_base"/>
    <child link="right_gripper_r_finger"/>
    <axis xyz="0 1 0"/>
    <limit lower="-0.020833" upper="0.0" effort="20" velocity="5"/>
  </joint>
  <!-- gripper endpoint: finger length 0.09 + 0.02 -->
  <link name="right_gripper">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.0001"/>
      <inertia ixx="1e-08" ixy="0" ixz="0" iyy="1e-08" iyz="0" izz="1e-08"/>
    </inertial>
  </link>
  <joint name="right_endpoint" type="fixed">
    <origin xyz="0 0 0.11" rpy="0 0 0"/>
    <parent link="right_gripper_base"/>
    <child link="right_gripper"/>
  </joint>
  <link name="right_torso_itb">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.0001"/>
      <inertia ixx="1e-08" ixy="0" ixz="0" iyy="1e-08" iyz="0" izz="1e-08"/>
    </inertial>
    <visual>
      <origin xyz="0 0 -0.004" rpy="0 0 0"/>
      <geometry><cylinder length="0.012" radius="0.035"/></geometry>
      <material name="light_grey"/>
    </visual>
  </link>
  <joint name="right_torso_itb_fixed" type="fixed">
    <origin xyz="-0.08897 -0.15593 0.389125" rpy="1.5708 0 0"/>
    <parent link="torso"/>
    <child link="right_torso_itb"/>
  </joint>
</robot>
