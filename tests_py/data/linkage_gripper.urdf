<?xml version="1.0"?>
<!-- A parallel-linkage gripper made of primitives (the layout of Robotiq-like grippers), for
     graspd's cross-hand tests: each side an outer knuckle (a lever, a leaf link of its own),
     an inner knuckle and a pad, all driven by one joint through mimics. Approaches along +z.
     Sizes in metres. -->
<robot name="linkage_gripper">
  <link name="base">
    <collision>
      <origin xyz="0 0 0.02" rpy="0 0 0"/>
      <geometry>
        <box size="0.06 0.08 0.04"/>
      </geometry>
    </collision>
  </link>
  <joint name="l_outer_j" type="revolute">
    <parent link="base"/>
    <child link="l_outer"/>
    <origin xyz="0 0.015 0.04" rpy="0 0 0"/>
    <axis xyz="-1 0 0"/>
    <limit lower="0" upper="0.8" effort="1" velocity="1"/>
  </joint>
  <link name="l_outer">
    <collision>
      <origin xyz="0 0.01 0.02" rpy="-0.5 0 0"/>
      <geometry>
        <box size="0.02 0.008 0.04"/>
      </geometry>
    </collision>
  </link>
  <joint name="l_inner_j" type="revolute">
    <parent link="base"/>
    <child link="l_inner"/>
    <origin xyz="0 0.008 0.05" rpy="0 0 0"/>
    <axis xyz="-1 0 0"/>
    <limit lower="0" upper="0.8" effort="1" velocity="1"/>
    <mimic joint="l_outer_j" multiplier="1.0" offset="0"/>
  </joint>
  <link name="l_inner">
    <collision>
      <origin xyz="0 0.012 0.025" rpy="-0.5 0 0"/>
      <geometry>
        <box size="0.02 0.008 0.05"/>
      </geometry>
    </collision>
  </link>
  <joint name="l_pad_j" type="revolute">
    <parent link="l_inner"/>
    <child link="l_pad"/>
    <origin xyz="0 0.025 0.045" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="0" upper="0.8" effort="1" velocity="1"/>
    <mimic joint="l_outer_j" multiplier="1.0" offset="0"/>
  </joint>
  <link name="l_pad">
    <collision>
      <origin xyz="0 -0.003 0.015" rpy="0 0 0"/>
      <geometry>
        <box size="0.02 0.006 0.035"/>
      </geometry>
    </collision>
  </link>
  <joint name="r_outer_j" type="revolute">
    <parent link="base"/>
    <child link="r_outer"/>
    <origin xyz="0 -0.015 0.04" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="0" upper="0.8" effort="1" velocity="1"/>
    <mimic joint="l_outer_j" multiplier="1.0" offset="0"/>
  </joint>
  <link name="r_outer">
    <collision>
      <origin xyz="0 -0.01 0.02" rpy="0.5 0 0"/>
      <geometry>
        <box size="0.02 0.008 0.04"/>
      </geometry>
    </collision>
  </link>
  <joint name="r_inner_j" type="revolute">
    <parent link="base"/>
    <child link="r_inner"/>
    <origin xyz="0 -0.008 0.05" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="0" upper="0.8" effort="1" velocity="1"/>
    <mimic joint="l_outer_j" multiplier="1.0" offset="0"/>
  </joint>
  <link name="r_inner">
    <collision>
      <origin xyz="0 -0.012 0.025" rpy="0.5 0 0"/>
      <geometry>
        <box size="0.02 0.008 0.05"/>
      </geometry>
    </collision>
  </link>
  <joint name="r_pad_j" type="revolute">
    <parent link="r_inner"/>
    <child link="r_pad"/>
    <origin xyz="0 -0.025 0.045" rpy="0 0 0"/>
    <axis xyz="-1 0 0"/>
    <limit lower="0" upper="0.8" effort="1" velocity="1"/>
    <mimic joint="l_outer_j" multiplier="1.0" offset="0"/>
  </joint>
  <link name="r_pad">
    <collision>
      <origin xyz="0 0.003 0.015" rpy="0 0 0"/>
      <geometry>
        <box size="0.02 0.006 0.035"/>
      </geometry>
    </collision>
  </link>
</robot>
