<?xml version="1.0"?>
<!-- A Barrett-like hand made of primitives, for graspd's cross-hand tests: three fingers on a
     round palm that all point out of it (+z) when open; two turn about the palm normal with a
     coupled spread (the second mimics the first, mirrored), the third stands opposite; one
     flexion drives every proximal joint, the distal joints mimic it at a third. It is a
     gripper (the fingers close toward each other, not over the palm) with three jaws.
     Sizes in metres. -->
<robot name="barrett_like">
  <link name="palm">
    <collision>
      <origin xyz="0 0 0.015" rpy="0 0 0"/>
      <geometry>
        <cylinder radius="0.04" length="0.03"/>
      </geometry>
    </collision>
  </link>
  <joint name="s0" type="revolute">
    <parent link="palm"/>
    <child link="s0_l"/>
    <origin xyz="0.03 0.035 0.03" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="0" upper="3.14" effort="1" velocity="1"/>
  </joint>
  <link name="s0_l">
    <collision>
      <origin xyz="0 0 0.005" rpy="0 0 0"/>
      <geometry>
        <cylinder radius="0.01" length="0.01"/>
      </geometry>
    </collision>
  </link>
  <joint name="p0" type="revolute">
    <parent link="s0_l"/>
    <child link="p0_l"/>
    <origin xyz="0 0 0.01" rpy="0 0 0"/>
    <axis xyz="0 -1 0"/>
    <limit lower="0" upper="1.0" effort="1" velocity="1"/>
  </joint>
  <link name="p0_l">
    <collision>
      <origin xyz="0 0 0.025" rpy="0 0 0"/>
      <geometry>
        <box size="0.015 0.015 0.05"/>
      </geometry>
    </collision>
  </link>
  <joint name="d0" type="revolute">
    <parent link="p0_l"/>
    <child link="d0_l"/>
    <origin xyz="0 0 0.05" rpy="0 0 0"/>
    <axis xyz="0 -1 0"/>
    <limit lower="0" upper="0.8" effort="1" velocity="1"/>
    <mimic joint="p0" multiplier="0.33" offset="0"/>
  </joint>
  <link name="d0_l">
    <collision>
      <origin xyz="0 0 0.02" rpy="0 0 0"/>
      <geometry>
        <box size="0.014 0.014 0.04"/>
      </geometry>
    </collision>
  </link>
  <joint name="s1" type="revolute">
    <parent link="palm"/>
    <child link="s1_l"/>
    <origin xyz="0.03 -0.035 0.03" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3.14" upper="0" effort="1" velocity="1"/>
    <mimic joint="s0" multiplier="-1.0" offset="0"/>
  </joint>
  <link name="s1_l">
    <collision>
      <origin xyz="0 0 0.005" rpy="0 0 0"/>
      <geometry>
        <cylinder radius="0.01" length="0.01"/>
      </geometry>
    </collision>
  </link>
  <joint name="p1" type="revolute">
    <parent link="s1_l"/>
    <child link="p1_l"/>
    <origin xyz="0 0 0.01" rpy="0 0 0"/>
    <axis xyz="0 -1 0"/>
    <limit lower="0" upper="1.0" effort="1" velocity="1"/>
    <mimic joint="p0" multiplier="1.0" offset="0"/>
  </joint>
  <link name="p1_l">
    <collision>
      <origin xyz="0 0 0.025" rpy="0 0 0"/>
      <geometry>
        <box size="0.015 0.015 0.05"/>
      </geometry>
    </collision>
  </link>
  <joint name="d1" type="revolute">
    <parent link="p1_l"/>
    <child link="d1_l"/>
    <origin xyz="0 0 0.05" rpy="0 0 0"/>
    <axis xyz="0 -1 0"/>
    <limit lower="0" upper="0.8" effort="1" velocity="1"/>
    <mimic joint="p0" multiplier="0.33" offset="0"/>
  </joint>
  <link name="d1_l">
    <collision>
      <origin xyz="0 0 0.02" rpy="0 0 0"/>
      <geometry>
        <box size="0.014 0.014 0.04"/>
      </geometry>
    </collision>
  </link>
  <joint name="p2" type="revolute">
    <parent link="palm"/>
    <child link="p2_l"/>
    <origin xyz="-0.045 0.0 0.04" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="0" upper="1.0" effort="1" velocity="1"/>
    <mimic joint="p0" multiplier="1.0" offset="0"/>
  </joint>
  <link name="p2_l">
    <collision>
      <origin xyz="0 0 0.025" rpy="0 0 0"/>
      <geometry>
        <box size="0.015 0.015 0.05"/>
      </geometry>
    </collision>
  </link>
  <joint name="d2" type="revolute">
    <parent link="p2_l"/>
    <child link="d2_l"/>
    <origin xyz="0 0 0.05" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="0" upper="0.8" effort="1" velocity="1"/>
    <mimic joint="p0" multiplier="0.33" offset="0"/>
  </joint>
  <link name="d2_l">
    <collision>
      <origin xyz="0 0 0.02" rpy="0 0 0"/>
      <geometry>
        <box size="0.014 0.014 0.04"/>
      </geometry>
    </collision>
  </link>
</robot>
