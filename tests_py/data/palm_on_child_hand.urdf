<?xml version="1.0"?>
<!-- A five-finger hand made of primitives whose palm geometry sits on a fixed child link of a
     root link without geometry (as some exporters write hands), for graspd's cross-hand tests:
     four fingers and an opposed thumb hang from the root. The palm faces +x, the fingers point
     +z. Sizes in metres. -->
<robot name="palm_child">
  <link name="root"/>
  <link name="palm_geom">
    <collision>
      <origin xyz="0 0 0.05" rpy="0 0 0"/>
      <geometry>
        <box size="0.02 0.09 0.1"/>
      </geometry>
    </collision>
  </link>
  <joint name="palm_fix" type="fixed">
    <parent link="root"/>
    <child link="palm_geom"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
  </joint>
  <joint name="f0_0_j" type="revolute">
    <parent link="root"/>
    <child link="f0_0"/>
    <origin xyz="0.0 -0.033 0.1" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-0.1" upper="1.5" effort="1" velocity="1"/>
  </joint>
  <link name="f0_0">
    <collision>
      <origin xyz="0 0 0.0175" rpy="0 0 0"/>
      <geometry>
        <cylinder radius="0.009" length="0.035"/>
      </geometry>
    </collision>
  </link>
  <joint name="f0_1_j" type="revolute">
    <parent link="f0_0"/>
    <child link="f0_1"/>
    <origin xyz="0 0 0.035" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-0.1" upper="1.5" effort="1" velocity="1"/>
  </joint>
  <link name="f0_1">
    <collision>
      <origin xyz="0 0 0.0175" rpy="0 0 0"/>
      <geometry>
        <cylinder radius="0.009" length="0.035"/>
      </geometry>
    </collision>
  </link>
  <joint name="f0_2_j" type="revolute">
    <parent link="f0_1"/>
    <child link="f0_2"/>
    <origin xyz="0 0 0.035" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-0.1" upper="1.5" effort="1" velocity="1"/>
  </joint>
  <link name="f0_2">
    <collision>
      <origin xyz="0 0 0.0175" rpy="0 0 0"/>
      <geometry>
        <cylinder radius="0.009" length="0.035"/>
      </geometry>
    </collision>
  </link>
  <joint name="f1_0_j" type="revolute">
    <parent link="root"/>
    <child link="f1_0"/>
    <origin xyz="0.0 -0.011 0.1" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-0.1" upper="1.5" effort="1" velocity="1"/>
  </joint>
  <link name="f1_0">
    <collision>
      <origin xyz="0 0 0.0175" rpy="0 0 0"/>
      <geometry>
        <cylinder radius="0.009" length="0.035"/>
      </geometry>
    </collision>
  </link>
  <joint name="f1_1_j" type="revolute">
    <parent link="f1_0"/>
    <child link="f1_1"/>
    <origin xyz="0 0 0.035" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-0.1" upper="1.5" effort="1" velocity="1"/>
  </joint>
  <link name="f1_1">
    <collision>
      <origin xyz="0 0 0.0175" rpy="0 0 0"/>
      <geometry>
        <cylinder radius="0.009" length="0.035"/>
      </geometry>
    </collision>
  </link>
  <joint name="f1_2_j" type="revolute">
    <parent link="f1_1"/>
    <child link="f1_2"/>
    <origin xyz="0 0 0.035" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-0.1" upper="1.5" effort="1" velocity="1"/>
  </joint>
  <link name="f1_2">
    <collision>
      <origin xyz="0 0 0.0175" rpy="0 0 0"/>
      <geometry>
        <cylinder radius="0.009" length="0.035"/>
      </geometry>
    </collision>
  </link>
  <joint name="f2_0_j" type="revolute">
    <parent link="root"/>
    <child link="f2_0"/>
    <origin xyz="0.0 0.011 0.1" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-0.1" upper="1.5" effort="1" velocity="1"/>
  </joint>
  <link name="f2_0">
    <collision>
      <origin xyz="0 0 0.0175" rpy="0 0 0"/>
      <geometry>
        <cylinder radius="0.009" length="0.035"/>
      </geometry>
    </collision>
  </link>
  <joint name="f2_1_j" type="revolute">
    <parent link="f2_0"/>
    <child link="f2_1"/>
    <origin xyz="0 0 0.035" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-0.1" upper="1.5" effort="1" velocity="1"/>
  </joint>
  <link name="f2_1">
    <collision>
      <origin xyz="0 0 0.0175" rpy="0 0 0"/>
      <geometry>
        <cylinder radius="0.009" length="0.035"/>
      </geometry>
    </collision>
  </link>
  <joint name="f2_2_j" type="revolute">
    <parent link="f2_1"/>
    <child link="f2_2"/>
    <origin xyz="0 0 0.035" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-0.1" upper="1.5" effort="1" velocity="1"/>
  </joint>
  <link name="f2_2">
    <collision>
      <origin xyz="0 0 0.0175" rpy="0 0 0"/>
      <geometry>
        <cylinder radius="0.009" length="0.035"/>
      </geometry>
    </collision>
  </link>
  <joint name="f3_0_j" type="revolute">
    <parent link="root"/>
    <child link="f3_0"/>
    <origin xyz="0.0 0.033 0.1" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-0.1" upper="1.5" effort="1" velocity="1"/>
  </joint>
  <link name="f3_0">
    <collision>
      <origin xyz="0 0 0.0175" rpy="0 0 0"/>
      <geometry>
        <cylinder radius="0.009" length="0.035"/>
      </geometry>
    </collision>
  </link>
  <joint name="f3_1_j" type="revolute">
    <parent link="f3_0"/>
    <child link="f3_1"/>
    <origin xyz="0 0 0.035" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-0.1" upper="1.5" effort="1" velocity="1"/>
  </joint>
  <link name="f3_1">
    <collision>
      <origin xyz="0 0 0.0175" rpy="0 0 0"/>
      <geometry>
        <cylinder radius="0.009" length="0.035"/>
      </geometry>
    </collision>
  </link>
  <joint name="f3_2_j" type="revolute">
    <parent link="f3_1"/>
    <child link="f3_2"/>
    <origin xyz="0 0 0.035" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-0.1" upper="1.5" effort="1" velocity="1"/>
  </joint>
  <link name="f3_2">
    <collision>
      <origin xyz="0 0 0.0175" rpy="0 0 0"/>
      <geometry>
        <cylinder radius="0.009" length="0.035"/>
      </geometry>
    </collision>
  </link>
  <joint name="t_0_j" type="revolute">
    <parent link="root"/>
    <child link="t_0"/>
    <origin xyz="0.015 0.02 0.0" rpy="0 1.9 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-1.4" upper="0.2" effort="1" velocity="1"/>
  </joint>
  <link name="t_0">
    <collision>
      <origin xyz="0 0 0.0175" rpy="0 0 0"/>
      <geometry>
        <cylinder radius="0.009" length="0.035"/>
      </geometry>
    </collision>
  </link>
  <joint name="t_1_j" type="revolute">
    <parent link="t_0"/>
    <child link="t_1"/>
    <origin xyz="0 0 0.035" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-1.4" upper="0.2" effort="1" velocity="1"/>
  </joint>
  <link name="t_1">
    <collision>
      <origin xyz="0 0 0.0175" rpy="0 0 0"/>
      <geometry>
        <cylinder radius="0.009" length="0.035"/>
      </geometry>
    </collision>
  </link>
</robot>
