<?xml version="1.0"?>
<!-- Link 'tip' is the child of two joints. -->
<robot name="two_parents">
  <link name="base"/>
  <link name="left"/>
  <link name="tip"/>
  <joint name="base_left" type="fixed"><parent link="base"/><child link="left"/></joint>
  <joint name="base_tip" type="fixed"><parent link="base"/><child link="tip"/></joint>
  <joint name="left_tip" type="fixed"><parent link="left"/><child link="tip"/></joint>
</robot>
