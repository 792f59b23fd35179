// Test hands shared by the kinematics tests: URDF text made of primitives only.
#pragma once

// Every joint type, mimic joints (one chained through another), all primitive shapes.
static const char* kHand = R"(<?xml version="1.0"?>
<robot name="testhand">
  <link name="world_mount"/>
  <link name="palm"><collision><origin xyz="0 0 0.02"/><geometry><box size="0.08 0.02 0.06"/></geometry></collision></link>
  <link name="f1"><collision><origin xyz="0 0 0.02" rpy="0.1 0 0"/><geometry><cylinder radius="0.01" length="0.04"/></geometry></collision></link>
  <link name="f2"><collision><geometry><sphere radius="0.012"/></geometry></collision></link>
  <link name="slider"><collision><geometry><box size="0.02 0.02 0.01"/></geometry></collision></link>
  <link name="tip"><collision><geometry><sphere radius="0.008"/></geometry></collision></link>
  <link name="m1"><collision><origin xyz="0 0 0.015"/><geometry><box size="0.015 0.015 0.03"/></geometry></collision></link>
  <link name="m2"><collision><origin xyz="0 0 0.01"/><geometry><box size="0.012 0.012 0.02"/></geometry></collision></link>
  <joint name="mount" type="fixed"><parent link="world_mount"/><child link="palm"/><origin xyz="0.1 0 0" rpy="0 0.3 0"/></joint>
  <joint name="j1" type="revolute"><parent link="palm"/><child link="f1"/>
    <origin xyz="0.03 0 0.05" rpy="0.2 -0.1 0.4"/><axis xyz="0 1 0.5"/><limit lower="-1" upper="1.5"/></joint>
  <joint name="j2" type="continuous"><parent link="f1"/><child link="f2"/><origin xyz="0 0 0.04"/><axis xyz="1 0 0"/></joint>
  <joint name="slide" type="prismatic"><parent link="palm"/><child link="slider"/>
    <origin xyz="-0.03 0 0.05" rpy="0 0 0.7"/><axis xyz="0 0 1"/><limit lower="0" upper="0.04"/></joint>
  <joint name="tipj" type="fixed"><parent link="f2"/><child link="tip"/><origin xyz="0 0.01 0.02"/></joint>
  <joint name="mj1" type="revolute"><parent link="palm"/><child link="m1"/>
    <origin xyz="0 0.02 0.06" rpy="0 0 -0.3"/><axis xyz="1 0 0"/><limit lower="-2" upper="2"/>
    <mimic joint="j1" multiplier="-0.5" offset="0.1"/></joint>
  <joint name="mj2" type="revolute"><parent link="m1"/><child link="m2"/>
    <origin xyz="0 0 0.03"/><axis xyz="0 1 0"/><limit lower="-2" upper="2"/>
    <mimic joint="mj1" multiplier="2.0" offset="-0.2"/></joint>
</robot>)";
