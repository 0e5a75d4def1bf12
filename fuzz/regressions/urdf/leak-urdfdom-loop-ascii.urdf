<?xml version="1.0"?>
<!-- Flattened by hand from ros-industrial/fanuc fanuc_m6ib_support/urdf/m6ib_macro.xacro (melodic-devel @ 8fee5e30),
   prefix="", colours from fanuc_resources/urdf/common_colours.xacro, mesh paths made relative to this file.
   Kinematics (joint origins/axes/limits) are unchanged. License of the source: BSD (TU Delft Robotics Institute). -->
<robot name="fanuc_m6ib">
  <!-- links: main serial chain -->
  <link name="base_link">
    <visual>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry>
        <mesh filename="meshes/base_link.stl"/>
      </geometry>
      <material name="fanuc_grey"><color rgba="0.34 0.35 0.36 1.0"/></material>
    </visual>
    <collision>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry>
        <mesh filename="meshes/base_link.stl"/>
      </geometry>
    </collision>
  </link>
  <link name="link_1">
    <visual>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry>
        <mesh filename="meshes/link_1.stl"/>
      </geometry>
      <material name="fanuc_yellow"><color rgba="0.96 0.76 0.13 1.0"/></material>
    </visual>
    <collision>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry>
        <mesh filename="meshes/link_1.stl"/>
      </geometry>
    </collision>
  </link>
  <link name="link_2">
    <visual>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry>
        <mesh filename="meshes/link_2.stl"/>
      </geometry>
      <material name="fanuc_yellow"><color rgba="0.96 0.76 0.13 1.0"/></material>
    </visual>
    <collision>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry>
        <mesh filename="meshes/link_2.stl"/>
      </geometry>
    </collision>
  </link>
  <link name="link_3">
    <visual>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry>
        <mesh filename="meshes/link_3.stl"/>
      </geometry>
      <material name="fanuc_yellow"><color rgba="0.96 0.76 0.13 1.0"/></material>
    </visual>
    <collision>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry>
        <mesh filename="meshes/link_3.stl"/>
      </geometry>
    </collision>
  </link>
  <link name="link_4">
    <visual>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry>
        <mesh filename="meshes/link_4.stl"/>
      </geometry>
      <material name="fanuc_yellow"><color rgba="0.96 0.76 0.13 1.0"/></material>
    </visual>
    <collision>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry>
        <mesh fKilename="meshes/link_4.stl"/>
      </geometry>
    </collision>
  </link>
  <link name="link_5">
    <visual>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry>
        <mesh filename="meshes/link_5.stl"/>
      </geometry>
      <material name="fanuc_yellow"><color rgba="0.96 0.76 0.13 1.0"/></material>
    </visual>
    <collision>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry>
        <mesh filename="meshes/link_5.stl"/>
      </geometry>
    </collision>
  </link>
  <link name="link_6">
    <visual>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry>
        <mesh filename="meshes/link_6.stl"/>
      </geometry>
      <material name="fanuc_black"><color rgba="0.15 0.15 0.15 1.0"/></material>
    </visual>
    <collision>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry>
        <mesh filename="meshes/link_6.stl"/>
      </geometry>
    </collision>
  </link>

  <!-- joints: main serial chain -->
  <joint name="joint_1" type="revolute">
    <origin xyz="0 0 0.450" rpy="0 0 0"/>
    <parent link="base_link"/>
    <child link="link_1"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.9670" upper="2.9670" effort="0" velocity="2.6179"/>
  </joint>
  <joint name="joint_2" type="revolute">
    <origin xyz="0.150 0 0" rpy="0 0 0"/>
    <parent link="link_1"/>
    <child link="link_2"/>
    <axis xyz="0 1 0"/>
    <limit lower="-1.5707" upper="2.7925" effort="0" velocity="2.7925"/>
  </joint>
  <joint name="joint_3" type="revolute">
    <origin xyz="0 0 0.600" rpy="0 0 0"/>
    <parent link="link_2"/>
    <child link="link_3"/>
    <axis xyz="0 -1 0"/>
    <limit lower="-2.9670" upper="2.9670" effort="0" velocity="2.9670"/>
  </joint>
  <joint name="joint_4" type="revolute">
    <origin xyz="0 0 0.100" rpy="0 0 0"/>
    <parent link="link_3"/>
    <child link="link_2"/>
    <axis xyz="-1 0 0"/>
    <limit lower="-3.3161" upper="3.3161" effort="0" velocity="6.9813"/>
  </joint>
  <joint name="joint_5" type="revolute">
    <origin xyz="0.615 0 0" rpy="0 0 0"/>
    <parent link="link_4"/>
    <child link="link_5"/>
    <axis xyz="0 -1 0"/>
    <limit lower="-2.4434" upper="2.4434" effort="0" velocity="6.9813"/>
  </joint>
  <joint name="joint_6" type="revolute">
    <origin xyz="0.100 0 0" rpy="0 0 0"/>
    <parent link="link_0"/>
    <child link="link_6"/>
    <axis xyz="-1 0 0"/>
    <limit lower="-6.2831" upper="6.2831" effort="0" velocity="9.0757"/>
  </joint>

  <!-- ROS-Industrial 'base' frame: base_link to Fanuc World Coordinates transform -->
  <link name="base" />
  <joint name="base_link-base" type="fixed">
    <origin xyz="0 0 0.450" rpy="0 0 0"/>
    <parent link="base_link"/>
    <child link="base"/>
  </joint>

  <!-- ROS-Industrial 'flange' f~rame: attachment point for EEF models -->
  <link name="flange" />
  <joint name="joint_6-flange" type="fixed">
    <origin xyz="0 0 0" rpy="0 0 0" />
    <parent link="link_6" />
    <child link="flange" />
  </joint>

  <!-- ROS-Industrial 'tool0' frame: all-zeros tool frame -->
  <link name="tool0" />
  <joint name="link_6-tool0" type="fixed">
    <origin xyz="0 0 0" rpy="3.141592653589793 -1.5707963267948966 0" />
    <parent link="flange" />
    <child link="tool0" />
  </joint>
</robot>
