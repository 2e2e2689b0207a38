<?xml version="1.0"?>
<!-- A planar two-link arm for throwing (issue 16): upper arm and forearm of 0.25 m each, their
     joints about z, the hand welded to the forearm's end. Masses and inertias are those of
     examples/two_link_planar.yaml's planar_chain (inertias about each link's centre of mass).
     Chain angles follow the base frame: q = 0 stretches the arm along x. -->
<robot name="two_link_throw">
  <link name="base"/>
  <link name="upper_arm">
    <inertial>
      <origin xyz="0.135 0 0"/>
      <mass value="0.42"/>
      <inertia ixx="2.18e-3" iyy="2.18e-3" izz="2.18e-3" ixy="0" ixz="0" iyz="0"/>
    </inertial>
  </link>
  <link name="forearm">
    <inertial>
      <origin xyz="0.098 0 0"/>
      <mass value="0.23"/>
      <inertia ixx="1.78e-3" iyy="1.78e-3" izz="1.78e-3" ixy="0" ixz="0" iyz="0"/>
    </inertial>
  </link>
  <link name="hand"/>
  <joint name="shoulder" type="revolute">
    <parent link="base"/>
    <child link="upper_arm"/>
    <origin xyz="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.0" upper="2.0" effort="10" velocity="10"/>
  </joint>
  <joint name="elbow" type="revolute">
    <parent link="upper_arm"/>
    <child link="forearm"/>
    <origin xyz="0.25 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.5" upper="2.5" effort="10" velocity="10"/>
  </joint>
  <joint name="wrist" type="fixed">
    <parent link="forearm"/>
    <child link="hand"/>
    <origin xyz="0.25 0 0"/>
  </joint>
</robot>
