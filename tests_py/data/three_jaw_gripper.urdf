<?xml version="1.0"?>
<!-- A three-jaw gripper made of primitives, for graspd's cross-hand tests and the
     generalisation table (docs/results.md): two jaws on one side against one on the other
     (the layout of TALOS's and many industrial three-finger grippers), one actuated joint, the
     other two jaws mimic it. The jaws hang along -z and splay 25 degrees outward when open, so
     the lone jaw points 50 degrees away from the pair: the hand-model inference takes it for a
     thumb (docs/method.md#hand-model). Closing brings the tips together across y. Sizes in
     metres. -->
<robot name="three_jaw_gripper">
  <link name="base">
    <collision><geometry><box size="0.08 0.07 0.03"/></geometry></collision>
    <inertial><mass value="0.4"/><inertia ixx="1e-4" iyy="1e-4" izz="1e-4" ixy="0" ixz="0" iyz="0"/></inertial>
  </link>

  <!-- jaw A (+y, +x): the actuated one; negative angles close it -->
  <joint name="close" type="revolute">
    <parent link="base"/><child link="jaw_a"/>
    <origin xyz="0.022 0.028 -0.015" rpy="0.436 0 0"/><axis xyz="1 0 0"/>
    <limit lower="-1.0" upper="0.1" effort="1" velocity="1"/>
  </joint>
  <link name="jaw_a">
    <collision><origin xyz="0 0 -0.035"/><geometry><box size="0.016 0.01 0.07"/></geometry></collision>
    <collision><origin xyz="0 0 -0.07" rpy="0 1.5708 0"/><geometry><cylinder radius="0.008" length="0.016"/></geometry></collision>
  </link>

  <!-- jaw B (+y, -x): mimics A -->
  <joint name="close_b" type="revolute">
    <parent link="base"/><child link="jaw_b"/>
    <origin xyz="-0.022 0.028 -0.015" rpy="0.436 0 0"/><axis xyz="1 0 0"/>
    <limit lower="-1.0" upper="0.1" effort="1" velocity="1"/>
    <mimic joint="close" multiplier="1.0" offset="0"/>
  </joint>
  <link name="jaw_b">
    <collision><origin xyz="0 0 -0.035"/><geometry><box size="0.016 0.01 0.07"/></geometry></collision>
    <collision><origin xyz="0 0 -0.07" rpy="0 1.5708 0"/><geometry><cylinder radius="0.008" length="0.016"/></geometry></collision>
  </link>

  <!-- jaw C (-y, centred): mirrors A -->
  <joint name="close_c" type="revolute">
    <parent link="base"/><child link="jaw_c"/>
    <origin xyz="0 -0.028 -0.015" rpy="-0.436 0 0"/><axis xyz="1 0 0"/>
    <limit lower="-0.1" upper="1.0" effort="1" velocity="1"/>
    <mimic joint="close" multiplier="-1.0" offset="0"/>
  </joint>
  <link name="jaw_c">
    <collision><origin xyz="0 0 -0.035"/><geometry><box size="0.024 0.01 0.07"/></geometry></collision>
    <collision><origin xyz="0 0 -0.07" rpy="0 1.5708 0"/><geometry><cylinder radius="0.008" length="0.024"/></geometry></collision>
  </link>
</robot>
