<?xml version="1.0"?>
<!-- written by kinodyn (docs/file-formats.md, URDF); the kinodyn elements are ignored by other URDF tools -->
<robot name="puma560">
  <kinodyn tool="flange" gravity="0.0 0.0 -9.81"/>
  <kinodyn_link body="waist_body" frame="waist"/>
  <kinodyn_link body="upper_arm_body" frame="upper_arm"/>
  <kinodyn_link body="forearm_body" frame="forearm"/>
  <kinodyn_link body="wrist1_body" frame="wrist1"/>
  <kinodyn_link body="wrist2_body" frame="wrist2"/>
  <kinodyn_drive joint="theta1" rotor_inertia="0.0002" gear_ratio="62.6111"/>
  <kinodyn_drive joint="theta2" rotor_inertia="0.0002" gear_ratio="107.815"/>
  <kinodyn_drive joint="theta3" rotor_inertia="0.0002" gear_ratio="53.7063"/>
  <kinodyn_drive joint="theta4" rotor_inertia="3.3e-5" gear_ratio="76.0364"/>
  <kinodyn_drive joint="theta5" rotor_inertia="3.3e-5" gear_ratio="71.923"/>
  <kinodyn_drive joint="theta6" rotor_inertia="3.3e-5" gear_ratio="76.686"/>
  <link name="base_link"/>
  <joint name="theta1" type="revolute">
    <parent link="base_link"/>
    <child link="waist_body"/>
    <axis xyz="0.0 0.0 1.0"/>
    <limit lower="-2.792526803190927" upper="2.792526803190927" effort="0.0" velocity="0.0"/>
    <dynamics damping="5.801821767950799" friction="25.983606500000004"/>
  </joint>
  <link name="waist_body">
    <inertial>
      <origin xyz="0.0 0.0 0.0"/>
      <mass value="0.001"/>
      <inertia ixx="0.175" ixy="0.0" ixz="0.0" iyy="0.175" iyz="0.0" izz="0.35"/>
    </inertial>
  </link>
  <joint name="waist_frame" type="fixed">
    <origin xyz="0.0 0.0 0.0" rpy="1.5707963267948966 0.0 0.0"/>
    <parent link="waist_body"/>
    <child link="waist"/>
  </joint>
  <link name="waist"/>
  <joint name="theta2" type="revolute">
    <parent link="waist"/>
    <child link="upper_arm_body"/>
    <axis xyz="0.0 0.0 1.0"/>
    <limit lower="-0.7853981633974483" upper="3.9269908169872414" effort="0.0" velocity="0.0"/>
    <dynamics damping="9.496868641825" friction="10.6197775"/>
  </joint>
  <link name="upper_arm_body">
    <inertial>
      <origin xyz="0.068 0.006 0.2275"/>
      <mass value="17.4"/>
      <inertia ixx="0.13" ixy="0.0" ixz="0.0" iyy="0.524" iyz="0.0" izz="0.539"/>
    </inertial>
  </link>
  <joint name="upper_arm_frame" type="fixed">
    <origin xyz="0.4318 0.0 0.0"/>
    <parent link="upper_arm_body"/>
    <child link="upper_arm"/>
  </joint>
  <link name="upper_arm"/>
  <joint name="theta3" type="revolute">
    <origin xyz="0.0 0.0 0.15005"/>
    <parent link="upper_arm"/>
    <child link="forearm_body"/>
    <axis xyz="0.0 0.0 1.0"/>
    <limit lower="-3.9269908169872414" upper="0.7853981633974483" effort="0.0" velocity="0.0"/>
    <dynamics damping="3.9804259903721997" friction="6.36419655"/>
  </joint>
  <link name="forearm_body">
    <inertial>
      <origin xyz="0.0 0.07 0.0141"/>
      <mass value="4.8"/>
      <inertia ixx="0.066" ixy="0.0" ixz="0.0" iyy="0.0125" iyz="0.0" izz="0.066"/>
    </inertial>
  </link>
  <joint name="forearm_frame" type="fixed">
    <origin xyz="0.0203 0.0 0.0" rpy="-1.5707963267948966 0.0 0.0"/>
    <parent link="forearm_body"/>
    <child link="forearm"/>
  </joint>
  <link name="forearm"/>
  <joint name="theta4" type="revolute">
    <origin xyz="0.0 0.0 0.4318"/>
    <parent link="forearm"/>
    <child link="wrist1_body"/>
    <axis xyz="0.0 0.0 1.0"/>
    <limit lower="-1.9198621771937625" upper="2.96705972839036" effort="0.0" velocity="0.0"/>
    <dynamics damping="0.411645229697152" friction="1.06831142"/>
  </joint>
  <link name="wrist1_body">
    <inertial>
      <origin xyz="0.0 0.0 0.019"/>
      <mass value="0.82"/>
      <inertia ixx="0.0018" ixy="0.0" ixz="0.0" iyy="0.0018" iyz="0.0" izz="0.0013"/>
    </inertial>
  </link>
  <joint name="wrist1_frame" type="fixed">
    <origin xyz="0.0 0.0 0.0" rpy="1.5707963267948966 0.0 0.0"/>
    <parent link="wrist1_body"/>
    <child link="wrist1"/>
  </joint>
  <link name="wrist1"/>
  <joint name="theta5" type="revolute">
    <parent link="wrist1"/>
    <child link="wrist2_body"/>
    <axis xyz="0.0 0.0 1.0"/>
    <limit lower="-1.7453292519943295" upper="1.7453292519943295" effort="0.0" velocity="0.0"/>
    <dynamics damping="0.4272830209354" friction="0.85444524"/>
  </joint>
  <link name="wrist2_body">
    <inertial>
      <origin xyz="0.0 0.0 0.0"/>
      <mass value="0.34"/>
      <inertia ixx="0.0003" ixy="0.0" ixz="0.0" iyy="0.0003" iyz="0.0" izz="0.0004"/>
    </inertial>
  </link>
  <joint name="wrist2_frame" type="fixed">
    <origin xyz="0.0 0.0 0.0" rpy="-1.5707963267948966 0.0 0.0"/>
    <parent link="wrist2_body"/>
    <child link="wrist2"/>
  </joint>
  <link name="wrist2"/>
  <joint name="theta6" type="revolute">
    <parent link="wrist2"/>
    <child link="flange"/>
    <axis xyz="0.0 0.0 1.0"/>
    <limit lower="-4.642575810304916" upper="4.642575810304916" effort="0.0" velocity="0.0"/>
    <dynamics damping="0.2158232532732" friction="0.55443978"/>
  </joint>
  <link name="flange">
    <inertial>
      <origin xyz="0.0 0.0 0.032"/>
      <mass value="0.09"/>
      <inertia ixx="0.00015" ixy="0.0" ixz="0.0" iyy="0.00015" iyz="0.0" izz="4e-5"/>
    </inertial>
  </link>
</robot>
