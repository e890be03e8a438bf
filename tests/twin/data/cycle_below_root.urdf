<?xml version="1.0"?>
<!-- A root, and a loop b -> c -> b that is not reachable from it. -->
<robot name="cycle_below_root">
  <link name="root"/>
  <link name="a"/>
  <link name="b"/>
  <link name="c"/>
  <joint name="root_a" type="fixed"><parent link="root"/><child link="a"/></joint>
  <joint name="bc" type="fixed"><parent link="b"/><child link="c"/></joint>
  <joint name="cb" type="fixed"><parent link="c"/><child link="b"/></joint>
</robot>
