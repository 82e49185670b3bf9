<?xml version="1.0"?>
<!-- Written for kinodyn's tests (not taken from any robot): a 3-DoF arm on a
     fixed pedestal, a continuous wrist, a fixed flange and camera, a two-finger
     gripper whose second finger mimics the first, and every kind of visual. -->
<robot name="branched">
  <material name="grey"><color rgba="0.5 0.5 0.5 1"/></material>
  <gazebo reference="upper"><material>Gazebo/Orange</material></gazebo>
  <link name="world"/>
  <joint name="pedestal_joint" type="fixed">
    <origin xyz="0 0 0.5"/>
    <parent link="world"/>
    <child link="pedestal"/>
  </joint>
  <link name="pedestal">
    <inertial><mass value="10"/><inertia ixx="1" ixy="0" ixz="0" iyy="1" iyz="0" izz="1"/></inertial>
    <visual><geometry><cylinder radius="0.1" length="0.5"/></geometry><material name="grey"/></visual>
  </link>
  <joint name="shoulder" type="revolute">
    <origin xyz="0 0 0.1" rpy="0 0 1.5707963267948966"/>
    <parent link="pedestal"/>
    <child link="upper"/>
    <axis xyz="0 0 2"/>
    <limit lower="-3" upper="3" effort="50" velocity="2"/>
    <dynamics damping="0.5" friction="0.1"/>
  </joint>
  <link name="upper">
    <inertial>
      <origin xyz="0.2 0 0"/>
      <mass value="2"/>
      <inertia ixx="0.01" ixy="0" ixz="0" iyy="0.05" iyz="0" izz="0.05"/>
    </inertial>
    <visual>
      <origin xyz="0.2 0 0" rpy="0 1.5707963267948966 0"/>
      <geometry><box size="0.4 0.05 0.05"/></geometry>
      <material name="orange"><color rgba="1 0.5 0 1"/></material>
    </visual>
    <visual><geometry><mesh filename="package://testpkg/meshes/elbow.dae"/></geometry></visual>
    <collision><geometry><mesh filename="package://testpkg/meshes/elbow.stl" scale="0.001 0.001 0.001"/></geometry></collision>
  </link>
  <joint name="elbow" type="prismatic">
    <origin xyz="0.4 0 0"/>
    <parent link="upper"/>
    <child link="fore"/>
    <limit lower="0" upper="0.2" effort="100" velocity="0.5"/>
  </joint>
  <link name="fore">
    <inertial>
      <origin xyz="0.1 0 0"/>
      <mass value="1"/>
      <inertia ixx="0.001" ixy="0" ixz="0" iyy="0.004" iyz="0" izz="0.004"/>
    </inertial>
    <visual><geometry><sphere radius="0.04"/></geometry></visual>
    <visual><geometry><mesh filename="meshes/odd.stl" scale="1 2 1"/></geometry></visual>
  </link>
  <joint name="fore_to_sensor" type="fixed">
    <origin xyz="0.1 0.05 0"/>
    <parent link="fore"/>
    <child link="sensor"/>
  </joint>
  <link name="sensor">
    <inertial>
      <origin xyz="0 0 0.01" rpy="0 0 1.5707963267948966"/>
      <mass value="0.5"/>
      <inertia ixx="0.0002" ixy="0" ixz="0" iyy="0.0001" iyz="0" izz="0.0001"/>
    </inertial>
  </link>
  <joint name="wrist" type="continuous">
    <origin xyz="0.2 0 0"/>
    <parent link="fore"/>
    <child link="hand"/>
    <axis xyz="1 0 0"/>
  </joint>
  <link name="hand">
    <inertial><mass value="0.4"/><inertia ixx="0.0004" ixy="0" ixz="0" iyy="0.0004" iyz="0" izz="0.0004"/></inertial>
    <visual><geometry><mesh filename="meshes/hand.stl"/></geometry></visual>
  </link>
  <joint name="hand_to_flange" type="fixed">
    <origin xyz="0.05 0 0"/>
    <parent link="hand"/>
    <child link="flange"/>
  </joint>
  <link name="flange"/>
  <joint name="finger1_joint" type="prismatic">
    <origin xyz="0.03 0.01 0"/>
    <parent link="flange"/>
    <child link="finger1"/>
    <axis xyz="0 1 0"/>
    <limit lower="0" upper="0.04" effort="20" velocity="0.2"/>
  </joint>
  <link name="finger1">
    <inertial><mass value="0.1"/><inertia ixx="0" ixy="0" ixz="0" iyy="0" iyz="0" izz="0"/></inertial>
  </link>
  <joint name="finger2_joint" type="prismatic">
    <origin xyz="0.03 -0.01 0"/>
    <parent link="flange"/>
    <child link="finger2"/>
    <axis xyz="0 -1 0"/>
    <limit lower="0" upper="0.04" effort="20" velocity="0.2"/>
    <mimic joint="finger1_joint"/>
  </joint>
  <link name="finger2">
    <inertial><origin xyz="0 -0.01 0"/><mass value="0.1"/><inertia ixx="0" ixy="0" ixz="0" iyy="0" iyz="0" izz="0"/></inertial>
  </link>
  <transmission name="t1"><type>transmission_interface/SimpleTransmission</type></transmission>
</robot>
