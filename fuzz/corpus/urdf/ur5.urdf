<?xml version="1.0"?>
<!-- written by kinodyn (docs/file-formats.md, URDF); the kinodyn elements are ignored by other URDF tools -->
<robot name="ur5">
  <kinodyn tool="wrist_3" gravity="0.0 0.0 -9.81"/>
  <kinodyn_link body="shoulder_body" frame="shoulder"/>
  <kinodyn_link body="upper_arm_body" frame="upper_arm"/>
  <kinodyn_link body="forearm_body" frame="forearm"/>
  <kinodyn_link body="wrist_1_body" frame="wrist_1"/>
  <kinodyn_link body="wrist_2_body" frame="wrist_2"/>
  <link name="base_link"/>
  <joint name="shoulder_pan" type="revolute">
    <origin xyz="0.0 0.0 0.089159"/>
    <parent link="base_link"/>
    <child link="shoulder_body"/>
    <axis xyz="0.0 0.0 1.0"/>
    <limit lower="-6.283185307179586" upper="6.283185307179586" effort="150.0" velocity="3.141592653589793"/>
  </joint>
  <link name="shoulder_body">
    <inertial>
      <origin xyz="0.0 -0.00193 -0.02561"/>
      <mass value="3.7"/>
      <inertia ixx="0.010267499999999999" ixy="0.0" ixz="0.0" iyy="0.010267499999999999" iyz="0.0" izz="0.00666"/>
    </inertial>
  </link>
  <joint name="shoulder_frame" type="fixed">
    <origin xyz="0.0 0.0 0.0" rpy="1.5707963267948966 0.0 0.0"/>
    <parent link="shoulder_body"/>
    <child link="shoulder"/>
  </joint>
  <link name="shoulder"/>
  <joint name="shoulder_lift" type="revolute">
    <parent link="shoulder"/>
    <child link="upper_arm_body"/>
    <axis xyz="0.0 0.0 1.0"/>
    <limit lower="-6.283185307179586" upper="6.283185307179586" effort="150.0" velocity="3.141592653589793"/>
  </joint>
  <link name="upper_arm_body">
    <inertial>
      <origin xyz="-0.2125 0.0 0.11336"/>
      <mass value="8.393"/>
      <inertia ixx="0.0151074" ixy="0.0" ixz="0.0" iyy="0.22689076666666672" iyz="0.0" izz="0.22689076666666672"/>
    </inertial>
  </link>
  <joint name="upper_arm_frame" type="fixed">
    <origin xyz="-0.425 0.0 0.0"/>
    <parent link="upper_arm_body"/>
    <child link="upper_arm"/>
  </joint>
  <link name="upper_arm"/>
  <joint name="elbow" type="revolute">
    <parent link="upper_arm"/>
    <child link="forearm_body"/>
    <axis xyz="0.0 0.0 1.0"/>
    <limit lower="-6.283185307179586" upper="6.283185307179586" effort="150.0" velocity="3.141592653589793"/>
  </joint>
  <link name="forearm_body">
    <inertial>
      <origin xyz="-0.24225 0.0 0.0265"/>
      <mass value="2.33"/>
      <inertia ixx="0.004194" ixy="0.0" ixz="0.0" iyy="0.03197149546875" iyz="0.0" izz="0.03197149546875"/>
    </inertial>
  </link>
  <joint name="forearm_frame" type="fixed">
    <origin xyz="-0.39225 0.0 0.0"/>
    <parent link="forearm_body"/>
    <child link="forearm"/>
  </joint>
  <link name="forearm"/>
  <joint name="wrist_1" type="revolute">
    <origin xyz="0.0 0.0 0.10915"/>
    <parent link="forearm"/>
    <child link="wrist_1_body"/>
    <axis xyz="0.0 0.0 1.0"/>
    <limit lower="-6.283185307179586" upper="6.283185307179586" effort="28.0" velocity="3.141592653589793"/>
  </joint>
  <link name="wrist_1_body">
    <inertial>
      <origin xyz="0.0 -0.01634 -0.0018"/>
      <mass value="1.219"/>
      <inertia ixx="0.0025599" ixy="0.0" ixz="0.0" iyy="0.0021942" iyz="0.0" izz="0.0025599"/>
    </inertial>
  </link>
  <joint name="wrist_1_frame" type="fixed">
    <origin xyz="0.0 0.0 0.0" rpy="1.5707963267948966 0.0 0.0"/>
    <parent link="wrist_1_body"/>
    <child link="wrist_1"/>
  </joint>
  <link name="wrist_1"/>
  <joint name="wrist_2" type="revolute">
    <origin xyz="0.0 0.0 0.09465"/>
    <parent link="wrist_1"/>
    <child link="wrist_2_body"/>
    <axis xyz="0.0 0.0 1.0"/>
    <limit lower="-6.283185307179586" upper="6.283185307179586" effort="28.0" velocity="3.141592653589793"/>
  </joint>
  <link name="wrist_2_body">
    <inertial>
      <origin xyz="0.0 0.01634 -0.0018"/>
      <mass value="1.219"/>
      <inertia ixx="0.0025599" ixy="0.0" ixz="0.0" iyy="0.0025599" iyz="0.0" izz="0.0021942"/>
    </inertial>
  </link>
  <joint name="wrist_2_frame" type="fixed">
    <origin xyz="0.0 0.0 0.0" rpy="-1.5707963267948966 0.0 0.0"/>
    <parent link="wrist_2_body"/>
    <child link="wrist_2"/>
  </joint>
  <link name="wrist_2"/>
  <joint name="wrist_3" type="revolute">
    <origin xyz="0.0 0.0 0.0823"/>
    <parent link="wrist_2"/>
    <child link="wrist_3"/>
    <axis xyz="0.0 0.0 1.0"/>
    <limit lower="-6.283185307179586" upper="6.283185307179586" effort="28.0" velocity="3.141592653589793"/>
  </joint>
  <link name="wrist_3">
    <inertial>
      <origin xyz="0.0 0.0 -0.001159"/>
      <mass value="0.1879"/>
      <inertia ixx="8.4695925e-5" ixy="0.0" ixz="0.0" iyy="8.4695925e-5" iyz="0.0" izz="0.0001321171875"/>
    </inertial>
  </link>
</robot>
