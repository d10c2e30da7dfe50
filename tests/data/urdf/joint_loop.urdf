<?xml version="1.0"?>
<!-- Joints that close a loop of links (upper_arm -> forearm -> upper_arm): urdfdom rejects it but
     leaks the links, so the loader refuses it first, naming the joint (found by fuzzing). -->
<robot name="joint_loop">
  <link name="upper_arm"/>
  <link name="forearm"/>
  <joint name="elbow" type="fixed">
    <parent link="upper_arm"/>
    <child link="forearm"/>
  </joint>
  <joint name="closing_elbow" type="fixed">
    <parent link="forearm"/>
    <child link="upper_arm"/>
  </joint>
</robot>
