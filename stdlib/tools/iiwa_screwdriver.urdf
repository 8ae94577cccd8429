<?xml version="1.0"?>
<!--
  Electric screwdriver for the KUKA LBR iiwa (the screw-into-nut cell).
  This is the project's generic model, not a vendor's product: a 30 mm adapter plate on the
  LBR's flange, a 50 mm diameter, 160 mm long driver body along the flange z axis, a 40 mm
  bit; TCP at the bit tip, 230 mm from the flange; mass 1.5 kg with its centre of gravity
  90 mm out. The figures are those of common 24 V fixtured screwdrivers of the M3-M6 class,
  rounded to conservative values. Replace it with the vendor's model for a real cell.
  Root link "mount" is the LBR's flange frame (robot.getFlange()); "tcp" is the bit tip.
-->
<robot name="iiwa_screwdriver">
  <link name="mount">
    <inertial><origin xyz="0 0 0.09"/><mass value="1.5"/><inertia ixx="0.004" ixy="0" ixz="0" iyy="0.004" iyz="0" izz="0.0005"/></inertial>
    <collision name="adapter">
      <origin xyz="0 0 0.015"/>
      <geometry><cylinder radius="0.05" length="0.03"/></geometry>
    </collision>
    <collision name="driver_body">
      <origin xyz="0 0 0.11"/>
      <geometry><cylinder radius="0.025" length="0.16"/></geometry>
    </collision>
  </link>
  <link name="bit">
    <collision name="bit">
      <origin xyz="0 0 0.02"/>
      <geometry><cylinder radius="0.004" length="0.04"/></geometry>
    </collision>
  </link>
  <link name="tcp"/>
  <joint name="mount_bit" type="fixed"><parent link="mount"/><child link="bit"/><origin xyz="0 0 0.19"/></joint>
  <joint name="mount_tcp" type="fixed"><parent link="mount"/><child link="tcp"/><origin xyz="0 0 0.23"/></joint>
</robot>
