<?xml version="1.0"?>
<!--
  Staubli RX160 six-axis arm for Vigil: kinematics plus conservative primitive collision geometry
  (no meshes), at most 16 primitives (robot::kMaxPrimitives). Units: metres, radians, rad/s.

  Kinematics, joint limits and velocity limits: ROS-Industrial staubli_rx160_support,
  urdf/rx160_macro.xacro (joint origins 0.55 / 0.15 / 0.825 / 0 / 0.625 / 0.11 m; limits
  +-160, +-137.5, +-150, +-270, -105..+120, +-270 deg; velocities 200, 200, 255, 315, 360,
  870 deg/s; effort values copied from there, unused by Vigil). The same figures give the
  arm's reach: 0.15 + 0.825 + 0.625 + 0.11 = 1.71 m from axis 1 to the flange.
  tool0 is the ROS-Industrial all-zeros tool frame on the flange (its flange/tool0 rotations of
  -90 and +90 deg about y cancel, so tool0 = link_6 here).

  Collision geometry: every primitive must ENCLOSE the real link (Vigil computes distances to
  it for a safety function, so too big is safe, too small is not). Sources and reasoning:
  - Outer sizes of the RX160 (public data sheet / photos): base column about 0.6 m across, upper
    arm about 0.3 m thick over its 0.825 m, forearm about 0.25 m thick over its 0.625 m, wrist
    about 0.2 m. Each primitive adds at least 0.05 m of margin to those figures.
  - Where the mass of each link sits: the inertial elements of the ROS-Industrial macro. The
    centre of mass of link_2 lies at y = +0.264 m, i.e. the upper arm runs beside the shoulder,
    offset +y from the kinematic plane (the RX series' side-mounted arm); link_3's centre of mass
    (y = +0.016) and link_4's (on the axis) are central. The upper arm primitive is therefore
    placed at y = +0.26 and the shoulder/elbow housings are widened towards +y.
  - Cylinders become capsules in Vigil (segment -L/2..+L/2 along z, radius r): their round
    ends add r beyond each end, which is where the joint housings are.
  These sizes have not been checked against the ROS-Industrial STL meshes; before relying on
  them for a real cell, compare with the mesh bounding boxes and enlarge where needed.
-->
<robot name="staubli_rx160">
  <!-- Fixed base and lower column up to the turret: footprint ~0.6 m, connector housing at the
       back (-x); box 0.80 (x) x 0.70 (y) x 0.45 (z) from the floor. -->
  <link name="base_link">
    <collision>
      <origin xyz="-0.05 0 0.225" rpy="0 0 0"/>
      <geometry>
        <box size="0.80 0.70 0.45"/>
      </geometry>
    </collision>
  </link>

  <!-- Turret (rotates with axis 1; frame at the height of axis 2, 0.55 m above the floor). -->
  <link name="link_1">
    <!-- Column of the turret: radius 0.34 (0.6 m column + margin), from 0.25 m above the floor
         (below the top of the base box, so nothing is left between them) up to the shoulder;
         the capsule's round ends reach 0.34 further. -->
    <collision>
      <origin xyz="0 0 -0.125" rpy="0 0 0"/>
      <geometry>
        <cylinder radius="0.34" length="0.35"/>
      </geometry>
    </collision>
    <!-- Shoulder housing around axis 2 (x = 0.15): gearbox and motor of axis 2, out to the
         side where the upper arm is attached; a sphere of radius 0.34 covers it in every
         position of the arm. -->
    <collision>
      <origin xyz="0.15 0 0" rpy="0 0 0"/>
      <geometry>
        <sphere radius="0.34"/>
      </geometry>
    </collision>
  </link>

  <!-- Upper arm: 0.825 m from axis 2 to axis 3, about 0.3 m thick, beside the shoulder
       (centre of mass y = +0.264). Cylinder along z at y = +0.26 from axis 2 to axis 3 with
       radius 0.22: the capsule spans y 0.04..0.48 and its round ends cover both joint
       hubs. -->
  <link name="link_2">
    <collision>
      <origin xyz="0 0.26 0.4125" rpy="0 0 0"/>
      <geometry>
        <cylinder radius="0.22" length="0.825"/>
      </geometry>
    </collision>
  </link>

  <!-- Elbow housing around axis 3 (gear of axis 3, bearing and motor of axis 4), centred
       close to the axis (centre of mass y = +0.016); radius 0.30, shifted +0.05 in y towards
       the upper arm it joins. -->
  <link name="link_3">
    <collision>
      <origin xyz="0 0.05 0" rpy="0 0 0"/>
      <geometry>
        <sphere radius="0.30"/>
      </geometry>
    </collision>
  </link>

  <!-- Forearm: 0.625 m from the elbow to axis 5, about 0.25 m thick, on the axis (centre of
       mass x = -0.016), with the fork that carries the wrist at its end. Radius 0.17; the
       capsule's ends cover the elbow bearing and the whole fork around axis 5. -->
  <link name="link_4">
    <collision>
      <origin xyz="0 0 0.3125" rpy="0 0 0"/>
      <geometry>
        <cylinder radius="0.17" length="0.625"/>
      </geometry>
    </collision>
  </link>

  <!-- Wrist body around axis 5, about 0.2 m across and 0.2 m long: sphere of radius 0.17
       centred 0.01 towards the flange (covers a 0.2 x 0.2 m cylinder around the axis, and the
       flange at 0.11). -->
  <link name="link_5">
    <collision>
      <origin xyz="0 0 0.01" rpy="0 0 0"/>
      <geometry>
        <sphere radius="0.17"/>
      </geometry>
    </collision>
  </link>

  <!-- Flange of axis 6 (frame on the flange face): disc of radius 0.08, 0.04 m deep behind the
       face; the capsule's end reaches 0.08 in front of the face. A tool needs its own
       geometry. -->
  <link name="link_6">
    <collision>
      <origin xyz="0 0 -0.02" rpy="0 0 0"/>
      <geometry>
        <cylinder radius="0.08" length="0.04"/>
      </geometry>
    </collision>
  </link>

  <link name="tool0"/>

  <joint name="joint_1" type="revolute">
    <origin xyz="0 0 0.55" rpy="0 0 0"/>
    <parent link="base_link"/>
    <child link="link_1"/>
    <axis xyz="0 0 1"/>
    <!-- +-160 deg, 200 deg/s -->
    <limit lower="-2.792526803190927" upper="2.792526803190927" effort="692.0" velocity="3.490658503988659"/>
  </joint>
  <joint name="joint_2" type="revolute">
    <origin xyz="0.15 0 0" rpy="0 0 0"/>
    <parent link="link_1"/>
    <child link="link_2"/>
    <axis xyz="0 1 0"/>
    <!-- +-137.5 deg, 200 deg/s -->
    <limit lower="-2.399827721492203" upper="2.399827721492203" effort="574.0" velocity="3.490658503988659"/>
  </joint>
  <joint name="joint_3" type="revolute">
    <origin xyz="0 0 0.825" rpy="0 0 0"/>
    <parent link="link_2"/>
    <child link="link_3"/>
    <axis xyz="0 1 0"/>
    <!-- +-150 deg, 255 deg/s -->
    <limit lower="-2.6179938779914944" upper="2.6179938779914944" effort="242.0" velocity="4.4505895925855405"/>
  </joint>
  <joint name="joint_4" type="revolute">
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <parent link="link_3"/>
    <child link="link_4"/>
    <axis xyz="0 0 1"/>
    <!-- +-270 deg, 315 deg/s -->
    <limit lower="-4.71238898038469" upper="4.71238898038469" effort="58.0" velocity="5.497787143782138"/>
  </joint>
  <joint name="joint_5" type="revolute">
    <origin xyz="0 0 0.625" rpy="0 0 0"/>
    <parent link="link_4"/>
    <child link="link_5"/>
    <axis xyz="0 1 0"/>
    <!-- -105..+120 deg, 360 deg/s -->
    <limit lower="-1.8325957145940461" upper="2.0943951023931953" effort="29.0" velocity="6.283185307179586"/>
  </joint>
  <joint name="joint_6" type="revolute">
    <origin xyz="0 0 0.11" rpy="0 0 0"/>
    <parent link="link_5"/>
    <child link="link_6"/>
    <axis xyz="0 0 1"/>
    <!-- +-270 deg, 870 deg/s -->
    <limit lower="-4.71238898038469" upper="4.71238898038469" effort="29.0" velocity="15.184364492350667"/>
  </joint>
  <joint name="joint_6-tool0" type="fixed">
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <parent link="link_6"/>
    <child link="tool0"/>
  </joint>
</robot>
