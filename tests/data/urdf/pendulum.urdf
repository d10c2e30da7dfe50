<?xml version="1.0"?>
<!-- A single pendulum (tests/sim/urdf_loader_test.cpp): link "bob" of mass 2 kg turns about the
     y axis of joint "swing"; its centre of mass is 0.3 m along x and its inertia about the centre
     of mass is 0.42 kg m^2 about y. The collider is a small sphere, whose own inertia would be
     far smaller: the dynamics only match the URDF inertia if the loader uses it. -->
<robot name="pendulum">
  <link name="world_anchor"/>
  <joint name="swing" type="continuous">
    <parent link="world_anchor"/>
    <child link="bob"/>
    <origin xyz="0 0 1" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
  </joint>
  <link name="bob">
    <inertial>
      <origin xyz="0.3 0 0" rpy="0 0 0"/>
      <mass value="2.0"/>
      <inertia ixx="0.25" ixy="0" ixz="0" iyy="0.42" iyz="0" izz="0.25"/>
    </inertial>
    <collision>
      <origin xyz="0.3 0 0" rpy="0 0 0"/>
      <geometry><sphere radius="0.05"/></geometry>
    </collision>
  </link>
</robot>
