<?xml version="1.0"?>
<!-- A three-finger hand made of primitives, for graspd's cross-hand tests and the
     generalisation table (docs/results.md): two fingers with a coupled spread (the second
     mimics the first, mirrored) and a distal joint that mimics the proximal; an opposed thumb
     on a continuous roll joint with a prismatic stage that slides it toward the fingers.
     The palm faces +x; the fingers hang along +z. Sizes in metres. -->
<robot name="three_finger_hand">
  <link name="palm">
    <collision><geometry><box size="0.02 0.08 0.08"/></geometry></collision>
    <inertial><mass value="0.3"/><inertia ixx="1e-4" iyy="1e-4" izz="1e-4" ixy="0" ixz="0" iyz="0"/></inertial>
  </link>

  <!-- finger A (+y) -->
  <joint name="a_spread" type="revolute">
    <parent link="palm"/><child link="a_base"/>
    <origin xyz="0 0.025 0.04"/><axis xyz="1 0 0"/>
    <limit lower="-0.3" upper="0.3" effort="1" velocity="1"/>
  </joint>
  <link name="a_base">
    <collision><origin xyz="0 0 0.005"/><geometry><cylinder radius="0.01" length="0.01"/></geometry></collision>
  </link>
  <joint name="a_proximal" type="revolute">
    <parent link="a_base"/><child link="a_prox"/>
    <origin xyz="0 0 0.01"/><axis xyz="0 1 0"/>
    <limit lower="-0.2" upper="1.6" effort="1" velocity="1"/>
  </joint>
  <link name="a_prox">
    <collision><origin xyz="0 0 0.025"/><geometry><cylinder radius="0.009" length="0.05"/></geometry></collision>
  </link>
  <joint name="a_distal" type="revolute">
    <parent link="a_prox"/><child link="a_dist"/>
    <origin xyz="0 0 0.05"/><axis xyz="0 1 0"/>
    <limit lower="-0.2" upper="1.6" effort="1" velocity="1"/>
    <mimic joint="a_proximal" multiplier="1.0" offset="0"/>
  </joint>
  <link name="a_dist">
    <collision><origin xyz="0 0 0.02"/><geometry><cylinder radius="0.008" length="0.04"/></geometry></collision>
    <collision><origin xyz="0 0 0.04"/><geometry><sphere radius="0.008"/></geometry></collision>
  </link>

  <!-- finger B (-y): spread coupled to A's, mirrored -->
  <joint name="b_spread" type="revolute">
    <parent link="palm"/><child link="b_base"/>
    <origin xyz="0 -0.025 0.04"/><axis xyz="1 0 0"/>
    <limit lower="-0.3" upper="0.3" effort="1" velocity="1"/>
    <mimic joint="a_spread" multiplier="-1.0" offset="0"/>
  </joint>
  <link name="b_base">
    <collision><origin xyz="0 0 0.005"/><geometry><cylinder radius="0.01" length="0.01"/></geometry></collision>
  </link>
  <joint name="b_proximal" type="revolute">
    <parent link="b_base"/><child link="b_prox"/>
    <origin xyz="0 0 0.01"/><axis xyz="0 1 0"/>
    <limit lower="-0.2" upper="1.6" effort="1" velocity="1"/>
  </joint>
  <link name="b_prox">
    <collision><origin xyz="0 0 0.025"/><geometry><cylinder radius="0.009" length="0.05"/></geometry></collision>
  </link>
  <joint name="b_distal" type="revolute">
    <parent link="b_prox"/><child link="b_dist"/>
    <origin xyz="0 0 0.05"/><axis xyz="0 1 0"/>
    <limit lower="-0.2" upper="1.6" effort="1" velocity="1"/>
    <mimic joint="b_proximal" multiplier="1.0" offset="0"/>
  </joint>
  <link name="b_dist">
    <collision><origin xyz="0 0 0.02"/><geometry><cylinder radius="0.008" length="0.04"/></geometry></collision>
    <collision><origin xyz="0 0 0.04"/><geometry><sphere radius="0.008"/></geometry></collision>
  </link>

  <!-- thumb: continuous roll, prismatic stage toward the fingers, one flexion joint -->
  <joint name="t_roll" type="continuous">
    <parent link="palm"/><child link="t_base"/>
    <origin xyz="0.01 0 -0.03" rpy="0 1.5708 0"/><axis xyz="0 0 1"/>
  </joint>
  <link name="t_base">
    <collision><origin xyz="0 0 0.005"/><geometry><cylinder radius="0.011" length="0.01"/></geometry></collision>
  </link>
  <joint name="t_slide" type="prismatic">
    <parent link="t_base"/><child link="t_stage"/>
    <origin xyz="0 0 0.01"/><axis xyz="0 0 1"/>
    <limit lower="0" upper="0.03" effort="1" velocity="1"/>
  </joint>
  <link name="t_stage">
    <collision><origin xyz="0 0 0.015"/><geometry><cylinder radius="0.01" length="0.03"/></geometry></collision>
  </link>
  <joint name="t_flex" type="revolute">
    <parent link="t_stage"/><child link="t_tip"/>
    <origin xyz="0 0 0.03"/><axis xyz="0 1 0"/>
    <limit lower="-1.6" upper="0.2" effort="1" velocity="1"/>
  </joint>
  <link name="t_tip">
    <collision><origin xyz="0 0 0.02"/><geometry><cylinder radius="0.009" length="0.04"/></geometry></collision>
    <collision><origin xyz="0 0 0.04"/><geometry><sphere radius="0.009"/></geometry></collision>
  </link>
</robot>
