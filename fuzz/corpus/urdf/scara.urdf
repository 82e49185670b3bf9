<?xml version="1.0"?>
<!-- written by kinodyn (docs/file-formats.md, URDF); the kinodyn elements are ignored by other URDF tools -->
<robot name="scara">
  <kinodyn tool="quill" gravity="0.0 9.81 0.0"/>
  <kinodyn_link body="carriage_body" frame="carriage"/>
  <kinodyn_link body="upper_arm_body" frame="upper_arm"/>
  <kinodyn_link body="forearm_body" frame="forearm"/>
  <kinodyn_link body="quill_body" frame="quill"/>
  <link name="base_link"/>
  <joint name="b1" type="prismatic">
    <parent link="base_link"/>
    <child link="carriage_body"/>
    <axis xyz="0.0 0.0 1.0"/>
    <limit lower="-0.2" upper="1.5" effort="0.0" velocity="0.0"/>
  </joint>
  <link name="carriage_body">
    <inertial>
      <origin xyz="0.0 0.05 0.0"/>
      <mass value="4.0"/>
      <inertia ixx="0.0167" ixy="0.0" ixz="0.0" iyy="0.0267" iyz="0.0" izz="0.0167"/>
    </inertial>
  </link>
  <joint name="carriage_frame" type="fixed">
    <origin xyz="0.0 0.0 0.0" rpy="1.5707963267948966 0.0 0.0"/>
    <parent link="carriage_body"/>
    <child link="carriage"/>
  </joint>
  <link name="carriage"/>
  <joint name="theta2" type="revolute">
    <origin xyz="0.0 0.0 0.2577"/>
    <parent link="carriage"/>
    <child link="upper_arm_body"/>
    <axis xyz="0.0 0.0 1.0"/>
    <limit lower="-3.141592653589793" upper="3.141592653589793" effort="0.0" velocity="0.0"/>
  </joint>
  <link name="upper_arm_body">
    <inertial>
      <origin xyz="0.2 0.0 0.0"/>
      <mass value="2.0"/>
      <inertia ixx="0.002" ixy="0.0" ixz="0.0" iyy="0.02667" iyz="0.0" izz="0.02667"/>
    </inertial>
  </link>
  <joint name="upper_arm_frame" type="fixed">
    <origin xyz="0.4 0.0 0.0"/>
    <parent link="upper_arm_body"/>
    <child link="upper_arm"/>
  </joint>
  <link name="upper_arm"/>
  <joint name="theta3" type="revolute">
    <parent link="upper_arm"/>
    <child link="forearm_body"/>
    <axis xyz="0.0 0.0 1.0"/>
    <limit lower="-3.141592653589793" upper="3.141592653589793" effort="0.0" velocity="0.0"/>
  </joint>
  <link name="forearm_body">
    <inertial>
      <origin xyz="0.125 0.0 0.0"/>
      <mass value="1.2"/>
      <inertia ixx="0.0006" ixy="0.0" ixz="0.0" iyy="0.00625" iyz="0.0" izz="0.00625"/>
    </inertial>
  </link>
  <joint name="forearm_frame" type="fixed">
    <origin xyz="0.25 0.0 0.0"/>
    <parent link="forearm_body"/>
    <child link="forearm"/>
  </joint>
  <link name="forearm"/>
  <joint name="b4" type="prismatic">
    <parent link="forearm"/>
    <child link="quill_body"/>
    <axis xyz="0.0 0.0 -1.0"/>
    <limit lower="-0.1" upper="0.2" effort="0.0" velocity="0.0"/>
  </joint>
  <link name="quill_body">
    <inertial>
      <origin xyz="0.0 0.0 0.1"/>
      <mass value="0.15"/>
      <inertia ixx="0.000504" ixy="0.0" ixz="0.0" iyy="0.000504" iyz="0.0" izz="7.5e-6"/>
    </inertial>
  </link>
  <joint name="quill_frame" type="fixed">
    <origin xyz="0.0 0.0 0.0" rpy="3.141592653589793 0.0 0.0"/>
    <parent link="quill_body"/>
    <child link="quill"/>
  </joint>
  <link name="quill"/>
</robot>
