<?xml version="1.0"?>
<!-- The robot of the chapter (DESIGN §2): a 140 kg base carrying a 7-DOF S-R-S arm of
     0.3/0.4/0.4/0.15 m. Every number is the DESIGN §2 table's; angles in rad (URDF), the
     table's +-90 deg rolls written as +-pi/2 to 17 digits. The chapter gives no joint limits:
     the limits below are ours, wide enough that the Table 4 motion never reaches them.
     tests/py/test_robot_urdf.py checks this file against DESIGN §2 and Pinocchio. -->
<robot name="chapter">
  <link name="base">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="140"/>
      <inertia ixx="18" ixy="0" ixz="0" iyy="20" iyz="0" izz="22"/>
    </inertial>
  </link>
  <joint name="joint1" type="revolute">
    <parent link="base"/>
    <child link="link1"/>
    <origin xyz="0.3 0 0.5" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit effort="200" velocity="3" lower="-6.283185307179586" upper="6.283185307179586"/>
  </joint>
  <link name="link1">
    <inertial>
      <origin xyz="0 0 0.15" rpy="0 0 0"/>
      <mass value="3.3"/>
      <inertia ixx="0.0056" ixy="0" ixz="0" iyy="0.0056" iyz="0" izz="0.0056"/>
    </inertial>
  </link>
  <joint name="joint2" type="revolute">
    <parent link="link1"/>
    <child link="link2"/>
    <origin xyz="0 0 0.3" rpy="-1.5707963267948966 0 0"/>
    <axis xyz="0 0 1"/>
    <limit effort="200" velocity="3" lower="-6.283185307179586" upper="6.283185307179586"/>
  </joint>
  <link name="link2">
    <inertial>
      <origin xyz="0 -0.2 0" rpy="0 0 0"/>
      <mass value="3.3"/>
      <inertia ixx="0.0056" ixy="0" ixz="0" iyy="0.0056" iyz="0" izz="0.0056"/>
    </inertial>
  </link>
  <joint name="joint3" type="revolute">
    <parent link="link2"/>
    <child link="link3"/>
    <origin xyz="0 -0.4 0" rpy="1.5707963267948966 0 0"/>
    <axis xyz="0 0 1"/>
    <limit effort="200" velocity="3" lower="-6.283185307179586" upper="6.283185307179586"/>
  </joint>
  <link name="link3">
    <inertial>
      <origin xyz="0 0 0.2" rpy="0 0 0"/>
      <mass value="3.3"/>
      <inertia ixx="0.0056" ixy="0" ixz="0" iyy="0.0056" iyz="0" izz="0.0056"/>
    </inertial>
  </link>
  <joint name="joint4" type="revolute">
    <parent link="link3"/>
    <child link="link4"/>
    <origin xyz="0 0 0.4" rpy="-1.5707963267948966 0 0"/>
    <axis xyz="0 0 1"/>
    <limit effort="200" velocity="3" lower="-6.283185307179586" upper="6.283185307179586"/>
  </joint>
  <link name="link4">
    <inertial>
      <origin xyz="0 -0.1 0" rpy="0 0 0"/>
      <mass value="3.3"/>
      <inertia ixx="0.0056" ixy="0" ixz="0" iyy="0.0056" iyz="0" izz="0.0056"/>
    </inertial>
  </link>
  <joint name="joint5" type="revolute">
    <parent link="link4"/>
    <child link="link5"/>
    <origin xyz="0 -0.2 0" rpy="1.5707963267948966 0 0"/>
    <axis xyz="0 0 1"/>
    <limit effort="200" velocity="3" lower="-6.283185307179586" upper="6.283185307179586"/>
  </joint>
  <link name="link5">
    <inertial>
      <origin xyz="0 0 0.1" rpy="0 0 0"/>
      <mass value="3.3"/>
      <inertia ixx="0.0056" ixy="0" ixz="0" iyy="0.0056" iyz="0" izz="0.0056"/>
    </inertial>
  </link>
  <joint name="joint6" type="revolute">
    <parent link="link5"/>
    <child link="link6"/>
    <origin xyz="0 0 0.2" rpy="-1.5707963267948966 0 0"/>
    <axis xyz="0 0 1"/>
    <limit effort="200" velocity="3" lower="-6.283185307179586" upper="6.283185307179586"/>
  </joint>
  <link name="link6">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="3.3"/>
      <inertia ixx="0.0056" ixy="0" ixz="0" iyy="0.0056" iyz="0" izz="0.0056"/>
    </inertial>
  </link>
  <joint name="joint7" type="revolute">
    <parent link="link6"/>
    <child link="link7"/>
    <origin xyz="0 0 0" rpy="1.5707963267948966 0 0"/>
    <axis xyz="0 0 1"/>
    <limit effort="200" velocity="3" lower="-6.283185307179586" upper="6.283185307179586"/>
  </joint>
  <link name="link7">
    <inertial>
      <origin xyz="0 0 0.075" rpy="0 0 0"/>
      <mass value="3.3"/>
      <inertia ixx="0.0056" ixy="0" ixz="0" iyy="0.0056" iyz="0" izz="0.0056"/>
    </inertial>
  </link>
  <!-- The end-effector (= wrist F/T sensor) frame: link 7's frame moved 0.15 m along its z. -->
  <joint name="ee_joint" type="fixed">
    <parent link="link7"/>
    <child link="ee"/>
    <origin xyz="0 0 0.15" rpy="0 0 0"/>
  </joint>
  <link name="ee"/>
</robot>
