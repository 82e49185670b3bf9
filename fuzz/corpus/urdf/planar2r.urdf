<?xml version="1.0"?>
<!-- written by kinodyn (docs/file-formats.md, URDF); the kinodyn elements are ignored by other URDF tools -->
<robot name="planar2r">
  <kinodyn tool="rod2" gravity="0.0 -9.81 0.0"/>
  <kinodyn_link body="rod1_body" frame="rod1"/>
  <kinodyn_link body="rod2_body" frame="rod2"/>
  <link name="base_link"/>
  <joint name="q1" type="continuous">
    <parent link="base_link"/>
    <child link="rod1_body"/>
    <axis xyz="0.0 0.0 1.0"/>
  </joint>
  <link name="rod1_body">
    <inertial>
      <origin xyz="0.5 0.0 0.0"/>
      <mass value="1.0"/>
      <inertia ixx="0.0" ixy="0.0" ixz="0.0" iyy="0.08333333333333333" iyz="0.0" izz="0.08333333333333333"/>
    </inertial>
  </link>
  <joint name="rod1_frame" type="fixed">
    <origin xyz="1.0 0.0 0.0"/>
    <parent link="rod1_body"/>
    <child link="rod1"/>
  </joint>
  <link name="rod1"/>
  <joint name="q2" type="continuous">
    <parent link="rod1"/>
    <child link="rod2_body"/>
    <axis xyz="0.0 0.0 1.0"/>
  </joint>
  <link name="rod2_body">
    <inertial>
      <origin xyz="0.5 0.0 0.0"/>
      <mass value="1.0"/>
      <inertia ixx="0.0" ixy="0.0" ixz="0.0" iyy="0.08333333333333333" iyz="0.0" izz="0.08333333333333333"/>
    </inertial>
  </link>
  <joint name="rod2_frame" type="fixed">
    <origin xyz="1.0 0.0 0.0"/>
    <parent link="rod2_body"/>
    <child link="rod2"/>
  </joint>
  <link name="rod2"/>
</robot>
