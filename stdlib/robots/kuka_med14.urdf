<?xml version="1.0"?>
<!--
  KUKA LBR Med 14 R820, in the Sunrise controller's conventions: the medical-device variant of the
  LBR iiwa 14 R820, with the same kinematics, axis ranges and speeds; this file is kuka_iiwa14.urdf's
  chain, limits and collision envelopes under the Med's name (that file's comment explains
  the conventions and the envelopes).

  Sources. KUKA's LBR Med specification could not be read here. The numbers are those of the
  lbr-stack (King's College London, who operate LBR Meds), lbr_fri_ros2_stack
  lbr_description/urdf/med14/med14_description.urdf.xacro (commit 0bc2fc46), a chain
  extracted from KUKA's CAD: base mounting surface to A2, A2 to A4, A4 to A6, A6 to the
  flange 360 / 420 / 400 / 126 mm, the LBR iiwa 14 R820's; and lbr_description/urdf/med14/joint_limits.yaml (commit 122a16a3):
  range of motion A1 +-170, A2 +-120, A3 +-170, A4 +-120, A5 +-170, A6 +-120, A7 +-175 deg
  speed A1-A7
  85, 85, 100, 75, 130, 135, 135 deg/s (here in rad/s), the LBR iiwa 14 R820's "Axis data".
-->
<robot name="kuka_med14">
  <link name="link_0">
    <collision name="base">
      <origin xyz="0 0 0.07875" rpy="0 0 0"/>
      <geometry><cylinder radius="0.105" length="0.1575"/></geometry>
    </collision>
  </link>
  <link name="link_1">
    <collision name="link_1"><origin xyz="0 0 0.10125"/><geometry><capsule radius="0.075" length="0.2025"/></geometry></collision>
  </link>
  <link name="link_2">
    <collision name="link_2"><origin xyz="0 0 0.10225"/><geometry><capsule radius="0.075" length="0.2045"/></geometry></collision>
  </link>
  <link name="link_3">
    <collision name="link_3"><origin xyz="0 0 0.10775"/><geometry><capsule radius="0.07" length="0.2155"/></geometry></collision>
  </link>
  <link name="link_4">
    <collision name="link_4"><origin xyz="0 0 0.09225"/><geometry><capsule radius="0.07" length="0.1845"/></geometry></collision>
  </link>
  <link name="link_5">
    <collision name="link_5"><origin xyz="0 0 0.10775"/><geometry><capsule radius="0.065" length="0.2155"/></geometry></collision>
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
    <origin xyz="0 0 0.1575" rpy="0 0 0"/><axis xyz="0 0 1"/>
    <limit lower="-2.9670597283903604" upper="2.9670597283903604" effort="320" velocity="1.4835298641951802"/>
  </joint>
  <joint name="A2" type="revolute">
    <parent link="link_1"/><child link="link_2"/>
    <origin xyz="0 0 0.2025" rpy="0 0 0"/><axis xyz="0 1 0"/>
    <limit lower="-2.0943951023931953" upper="2.0943951023931953" effort="320" velocity="1.4835298641951802"/>
  </joint>
  <joint name="A3" type="revolute">
    <parent link="link_2"/><child link="link_3"/>
    <origin xyz="0 0 0.2045" rpy="0 0 0"/><axis xyz="0 0 1"/>
    <limit lower="-2.9670597283903604" upper="2.9670597283903604" effort="176" velocity="1.7453292519943295"/>
  </joint>
  <joint name="A4" type="revolute">
    <parent link="link_3"/><child link="link_4"/>
    <origin xyz="0 0 0.2155" rpy="0 0 0"/><axis xyz="0 -1 0"/>
    <limit lower="-2.0943951023931953" upper="2.0943951023931953" effort="176" velocity="1.3089969389957472"/>
  </joint>
  <joint name="A5" type="revolute">
    <parent link="link_4"/><child link="link_5"/>
    <origin xyz="0 0 0.1845" rpy="0 0 0"/><axis xyz="0 0 1"/>
    <limit lower="-2.9670597283903604" upper="2.9670597283903604" effort="110" velocity="2.2689280275926285"/>
  </joint>
  <joint name="A6" type="revolute">
    <parent link="link_5"/><child link="link_6"/>
    <origin xyz="0 0 0.2155" rpy="0 0 0"/><axis xyz="0 1 0"/>
    <limit lower="-2.0943951023931953" upper="2.0943951023931953" effort="40" velocity="2.356194490192345"/>
  </joint>
  <joint name="A7" type="revolute">
    <parent link="link_6"/><child link="link_7"/>
    <origin xyz="0 0 0.081" rpy="0 0 0"/><axis xyz="0 0 1"/>
    <limit lower="-3.0543261909900767" upper="3.0543261909900767" effort="40" velocity="2.356194490192345"/>
  </joint>
  <joint name="flange_fixed" type="fixed">
    <parent link="link_7"/><child link="flange"/>
    <origin xyz="0 0 0.045" rpy="0 0 0"/>
  </joint>
</robot>
