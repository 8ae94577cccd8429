<?xml version="1.0"?>
<!--
  ABB IRB 140 (6 kg / 0.81 m), in the IRC5 controller's conventions.

  Kinematics: ABB, "Product specification IRB 140" (figure "Working range" and the main
  dimensions): height of axis 2 above the base mounting surface 352 mm, axis 2 offset from
  axis 1 70 mm, lower arm (axis 2 to axis 3) 360 mm, upper arm (axis 3 to the wrist centre,
  the intersection of axes 4 and 5) 380 mm, wrist centre to the tool flange 65 mm; no offset
  between axis 3 and axis 4. (These are NOT the IRB 2400 numbers that ship as "irb140" in
  some Python packages.)

  Conventions, as the FlexPendant shows them:
    * base_link is the robot base frame (origin on axis 1 at the mounting surface, x forward,
      z up);
    * at all-zero joints the lower arm is vertical and the upper arm horizontal, pointing +x;
    * axis 1 turns about +z; axes 2, 3 and 5 about +y (positive moves the arm forward/down);
      axes 4 and 6 about the upper arm's own axis (+x at zero);
    * "tool0" is the ABB tool0 frame on the flange: z out of the flange, so at zero joints
      tool0 is at [515, 0, 712] mm with quaternion [0.707107, 0, 0.707107, 0].

  Limits: same product specification, "Robot motion" table: axis 1 +-180, axis 2 -90..+110,
  axis 3 -230..+50, axis 4 +-200, axis 5 +-120, axis 6 +-400 deg; maximum axis speeds 200,
  200, 260, 360, 360, 450 deg/s (given here in rad/s).

  Collision geometry: envelopes sized from the dimension drawing of the same specification
  (base footprint about 400 x 450 mm, arm housings rounded up); they place shapes only.
-->
<robot name="abb_irb140">
  <link name="base_link">
    <collision name="base">
      <origin xyz="-0.03 0 0.07" rpy="0 0 0"/>
      <geometry><box size="0.40 0.40 0.14"/></geometry>
    </collision>
  </link>
  <link name="frame_link">
    <collision name="axis1_carousel">
      <origin xyz="0 0 0.2" rpy="0 0 0"/>
      <geometry><cylinder radius="0.14" length="0.12"/></geometry>
    </collision>
    <collision name="axis2_housing">
      <origin xyz="0.07 0 0.352" rpy="1.5707963267948966 0 0"/>
      <geometry><cylinder radius="0.11" length="0.26"/></geometry>
    </collision>
  </link>
  <link name="lower_arm_link">
    <collision name="lower_arm">
      <origin xyz="0 0 0.18" rpy="0 0 0"/>
      <geometry><capsule radius="0.075" length="0.36"/></geometry>
    </collision>
  </link>
  <link name="upper_arm_link">
    <collision name="axis3_housing">
      <origin xyz="0 0 0" rpy="0 1.5707963267948966 0"/>
      <geometry><capsule radius="0.09" length="0.2"/></geometry>
    </collision>
  </link>
  <link name="wrist_link">
    <!-- The tube ends where the axis-5 fork begins: its rounded end stops 65 mm short of
         axis 5 (the tilt housing covers the fork), so the flange can swing through the
         +-120 deg of axis 5 without touching it, as on the robot; it starts where it did,
         clear of the lower arm when the elbow folds. -->
    <collision name="upper_arm_tube">
      <origin xyz="0.23 0 0" rpy="0 1.5707963267948966 0"/>
      <geometry><capsule radius="0.055" length="0.06"/></geometry>
    </collision>
  </link>
  <link name="tilthouse_link">
    <collision name="tilt_housing">
      <origin xyz="0 0 0" rpy="1.5707963267948966 0 0"/>
      <geometry><capsule radius="0.05" length="0.08"/></geometry>
    </collision>
  </link>
  <link name="flange_link">
    <collision name="flange_disc">
      <origin xyz="-0.01 0 0" rpy="0 1.5707963267948966 0"/>
      <geometry><cylinder radius="0.032" length="0.02"/></geometry>
    </collision>
  </link>
  <link name="tool0"/>

  <joint name="joint_1" type="revolute">
    <parent link="base_link"/><child link="frame_link"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3.141592653589793" upper="3.141592653589793" effort="0" velocity="3.490658503988659"/>
  </joint>
  <joint name="joint_2" type="revolute">
    <parent link="frame_link"/><child link="lower_arm_link"/>
    <origin xyz="0.07 0 0.352" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-1.5707963267948966" upper="1.9198621771937625" effort="0" velocity="3.490658503988659"/>
  </joint>
  <joint name="joint_3" type="revolute">
    <parent link="lower_arm_link"/><child link="upper_arm_link"/>
    <origin xyz="0 0 0.36" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-4.014257279586958" upper="0.8726646259971648" effort="0" velocity="4.537856055185257"/>
  </joint>
  <joint name="joint_4" type="revolute">
    <parent link="upper_arm_link"/><child link="wrist_link"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-3.490658503988659" upper="3.490658503988659" effort="0" velocity="6.283185307179586"/>
  </joint>
  <joint name="joint_5" type="revolute">
    <parent link="wrist_link"/><child link="tilthouse_link"/>
    <origin xyz="0.38 0 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2.0943951023931953" upper="2.0943951023931953" effort="0" velocity="6.283185307179586"/>
  </joint>
  <joint name="joint_6" type="revolute">
    <parent link="tilthouse_link"/><child link="flange_link"/>
    <origin xyz="0.065 0 0" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-6.981317007977318" upper="6.981317007977318" effort="0" velocity="7.853981633974483"/>
  </joint>
  <joint name="tool0_fixed" type="fixed">
    <parent link="flange_link"/><child link="tool0"/>
    <origin xyz="0 0 0" rpy="0 1.5707963267948966 0"/>
  </joint>
</robot>
