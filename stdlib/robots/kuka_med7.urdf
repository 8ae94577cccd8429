<?xml version="1.0"?>
<!--
  KUKA LBR Med 7 R800, in the Sunrise controller's conventions: the medical-device variant of the
  LBR iiwa 7 R800, with the same kinematics, axis ranges and speeds; this file is kuka_iiwa7.urdf's
  chain, limits and collision envelopes under the Med's name (that file's comment explains
  the conventions and the envelopes).

  Sources. KUKA's LBR Med specification could not be read here. The numbers are those of the
  lbr-stack (King's College London, who operate LBR Meds), lbr_fri_ros2_stack
  lbr_description/urdf/med7/med7_description.urdf.xacro (commit 0bc2fc46), a chain
  extracted from KUKA's CAD: base mounting surface to A2, A2 to A4, A4 to A6, A6 to the
  flange 340 / 400 / 400 / 126 mm, the LBR iiwa 7 R800's; and lbr_description/urdf/med7/joint_limits.yaml (commit 31d3999e):
  range of motion A1 +-170, A2 +-120, A3 +-170, A4 +-120, A5 +-170, A6 +-120, A7 +-175 deg
  (that file for the Med 7 lists each 1 deg stricter, "to avoid hard limits"), speed A1-A7
  98, 98, 100, 130, 140, 180, 180 deg/s (here in rad/s), the LBR iiwa 7 R800's "Axis data".
-->
<robot name="kuka_med7">
  <link name="link_0">
    <collision name="base">
      <origin xyz="0 0 0.075" rpy="0 0 0"/>
      <geometry><cylinder radius="0.105" length="0.15"/></geometry>
    </collision>
  </link>
  <link name="link_1">
    <collision name="link_1"><origin xyz="0 0 0.095"/><geometry><capsule radius="0.075" length="0.19"/></geometry></collision>
  </link>
  <link name="link_2">
    <collision name="link_2"><origin xyz="0 0 0.105"/><geometry><capsule radius="0.075" length="0.21"/></geometry></collision>
  </link>
  <link name="link_3">
    <collision name="link_3"><origin xyz="0 0 0.095"/><geometry><capsule radius="0.07" length="0.19"/></geometry></collision>
  </link>
  <link name="link_4">
    <collision name="link_4"><origin xyz="0 0 0.105"/><geometry><capsule radius="0.07" length="0.21"/></geometry></collision>
  </link>
  <link name="link_5">
    <collision name="link_5"><origin xyz="0 0 0.095"/><geometry><capsule radius="0.065" length="0.19"/></geometry></collision>
  </link>
  <link name="link_6">
    <collision name="link_6"><origin xyz="0 0 0.0405"/><geometry><capsule radius="0.06" length="0.081"/></geometry></collision>
  </link>
  <link name="link_7">
    <collision name="link_7"><origin xyz="0 0 0.0225"/><geometry><cylinder radius="0.05" length="0.045"/></geometry></collision>
  </link>
  <link name="flange"/>

  <joint name="A1" type="revolute">
    <parent link="link_0"/><child link="link_1"/>
    <origin xyz="0 0 0.15" rpy="0 0 0"/><axis xyz="0 0 1"/>
    <limit lower="-2.9670597283903604" upper="2.9670597283903604" effort="320" velocity="1.710422666954443"/>
  </joint>
  <joint name="A2" type="revolute">
    <parent link="link_1"/><child link="link_2"/>
    <origin xyz="0 0 0.19" rpy="0 0 0"/><axis xyz="0 1 0"/>
    <limit lower="-2.0943951023931953" upper="2.0943951023931953" effort="320" velocity="1.710422666954443"/>
  </joint>
  <joint name="A3" type="revolute">
    <parent link="link_2"/><child link="link_3"/>
    <origin xyz="0 0 0.21" rpy="0 0 0"/><axis xyz="0 0 1"/>
    <limit lower="-2.9670597283903604" upper="2.9670597283903604" effort="176" velocity="1.7453292519943295"/>
  </joint>
  <joint name="A4" type="revolute">
    <parent link="link_3"/><child link="link_4"/>
    <origin xyz="0 0 0.19" rpy="0 0 0"/><axis xyz="0 -1 0"/>
    <limit lower="-2.0943951023931953" upper="2.0943951023931953" effort="176" velocity="2.2689280275926285"/>
  </joint>
  <joint name="A5" type="revolute">
    <parent link="link_4"/><child link="link_5"/>
    <origin xyz="0 0 0.21" rpy="0 0 0"/><axis xyz="0 0 1"/>
    <limit lower="-2.9670597283903604" upper="2.9670597283903604" effort="110" velocity="2.443460952792061"/>
  </joint>
  <joint name="A6" type="revolute">
    <parent link="link_5"/><child link="link_6"/>
    <origin xyz="0 0 0.19" rpy="0 0 0"/><axis xyz="0 1 0"/>
    <limit lower="-2.0943951023931953" upper="2.0943951023931953" effort="40" velocity="3.141592653589793"/>
  </joint>
  <joint name="A7" type="revolute">
    <parent link="link_6"/><child link="link_7"/>
    <origin xyz="0 0 0.081" rpy="0 0 0"/><axis xyz="0 0 1"/>
    <limit lower="-3.0543261909900767" upper="3.0543261909900767" effort="40" velocity="3.141592653589793"/>
  </joint>
  <joint name="flange_fixed" type="fixed">
    <parent link="link_7"/><child link="flange"/>
    <origin xyz="0 0 0.045" rpy="0 0 0"/>
  </joint>
</robot>
