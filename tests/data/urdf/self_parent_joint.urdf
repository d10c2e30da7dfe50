<?xml version="1.0"?>
<!-- A joint whose child is its own parent link (found by fuzzing: urdfdom leaks the link). -->
<robot name="self_parent_joint">
  <link name="hand"/>
  <joint name="twist" type="continuous">
    <parent link="hand"/>
    <child link="hand"/>
    <axis xyz="0 0 1"/>
  </joint>
</robot>
