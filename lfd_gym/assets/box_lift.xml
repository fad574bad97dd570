<!--
  Bimanual box-lift scene (lfd_gym/BoxLift-v0): two light-weight arms with five-fingered hands
  (box_lift_arm.xml, attached by lfd_gym.envs.box_lift with the prefixes "right_" and
  "left_" at the frames "right_mount" and "left_mount") in front of a table. World frame:
  x forward (away from the robot, across the table), y to the robot's left, z up; the table
  top is at z = 0.75 m and spans x 0.08 .. 1.00 m, y -0.65 .. 0.65 m. The arms hang from an
  overhead frame: their bases at (0.35, -+0.19, 1.66) m point down (A1 vertical), so that every
  grasp pose of the 50 x 50 cm object region lies within the LWR's reach (the wrist 0.40 to
  0.78 m from the shoulder A2, A4 within its +-120 deg). The object (built by the environment from its documented
  constants with MjSpec) stands on the table.

  Cartesian impedance of each hand (the paper: "the robot's arms were controlled using
  cartesian impedance control"): six MuJoCo position actuators with a site transmission from
  the hand's "palm" site to the fixed reference site "<side>_ref" (the hand's home pose). With
  a reference site an actuator's length is the palm's translation (m) or rotation-vector
  component (rad) along one axis of the reference frame, and its force (through the palm
  site's Jacobian, tau = J^T F) is

      F = kp (ctrl - length) - kv d(length)/dt,

  i.e. F = K (x_desired - x) - D xdot per axis: translational stiffness K = 1500 N/m and
  damping D = 80 N s/m (|F| <= 200 N per axis), rotational 60 N m/rad and 3 N m s/rad
  (|M| <= 20 N m). ctrl is the desired pose relative to the home pose, set by the environment
  once per decision (10 Hz). The arms' joint torque limits (box_lift_arm.xml) clamp the
  resulting joint torques.

  Physics step 2.5 ms (two steps per 5 ms sensor sample), implicitfast integration (the
  actuators' damping is integrated implicitly), elliptic friction cones.
-->
<mujoco model="box_lift">
  <compiler angle="degree" autolimits="true"/>
  <option timestep="0.0025" integrator="implicitfast" cone="elliptic" impratio="10">
    <flag multiccd="enable"/>
  </option>
  <size memory="8M"/>
  <visual>
    <global offwidth="640" offheight="480"/>
    <headlight ambient="0.35 0.35 0.35" diffuse="0.5 0.5 0.5"/>
  </visual>
  <default>
    <default class="impedance_lin">
      <position kp="1500" kv="80" forcerange="-200 200"/>
    </default>
    <default class="impedance_rot">
      <position kp="60" kv="3" forcerange="-20 20"/>
    </default>
  </default>
  <asset>
    <texture name="grid" type="2d" builtin="checker" rgb1="0.32 0.34 0.36" rgb2="0.26 0.28 0.3"
             width="512" height="512"/>
    <material name="grid" texture="grid" texrepeat="6 6" reflectance="0.05"/>
    <material name="wood" rgba="0.62 0.47 0.32 1"/>
  </asset>
  <worldbody>
    <light pos="0.5 -1 3" dir="0 0.3 -1" directional="true"/>
    <geom name="floor" type="plane" size="3 3 0.1" material="grid" contype="0" conaffinity="0"/>
    <body name="table" pos="0.54 0 0.725">
      <geom name="table" type="box" size="0.46 0.65 0.025" material="wood" contype="4"
            conaffinity="1" friction="0.6 0.005 0.0001"/>
      <geom name="leg" type="box" pos="0 0 -0.36" size="0.3 0.4 0.34" rgba="0.5 0.38 0.26 1"
            contype="0" conaffinity="0"/>
    </body>
    <!-- overhead frame carrying both arms: a beam and two posts behind the table -->
    <geom name="beam" type="box" pos="0.35 0 1.70" size="0.06 0.45 0.04" rgba="0.3 0.3 0.33 1"
          contype="0" conaffinity="0"/>
    <geom name="rail" type="box" pos="0.10 0 1.70" size="0.25 0.04 0.03" rgba="0.3 0.3 0.33 1"
          contype="0" conaffinity="0"/>
    <geom name="post" type="box" pos="-0.18 0 0.87" size="0.05 0.05 0.87"
          rgba="0.3 0.3 0.33 1" contype="0" conaffinity="0"/>
    <frame name="right_mount" pos="0.35 -0.19 1.66" euler="0 180 0"/>
    <frame name="left_mount" pos="0.35 0.19 1.66" euler="0 180 0"/>
    <!-- home poses of the palms; x along the fingers (forward), z the palm normal (inwards) -->
    <site name="right_ref" pos="0.45 -0.56 0.88" euler="-90 0 0" size="0.01" group="4"/>
    <site name="left_ref" pos="0.45 0.56 0.88" euler="90 0 0" size="0.01" group="4"/>
    <camera name="front" pos="1.75 0 1.85" mode="targetbody" target="table"/>
    <camera name="oblique" pos="1.75 -0.75 1.55" mode="targetbody" target="table"/>
    <camera name="top" pos="1.1 0 1.95" xyaxes="0 1 0 -0.83 0 0.56"/>
  </worldbody>
  <actuator>
    <position name="right_x" site="right_palm" refsite="right_ref" gear="1 0 0 0 0 0"
              class="impedance_lin"/>
    <position name="right_y" site="right_palm" refsite="right_ref" gear="0 1 0 0 0 0"
              class="impedance_lin"/>
    <position name="right_z" site="right_palm" refsite="right_ref" gear="0 0 1 0 0 0"
              class="impedance_lin"/>
    <position name="right_rx" site="right_palm" refsite="right_ref" gear="0 0 0 1 0 0"
              class="impedance_rot"/>
    <position name="right_ry" site="right_palm" refsite="right_ref" gear="0 0 0 0 1 0"
              class="impedance_rot"/>
    <position name="right_rz" site="right_palm" refsite="right_ref" gear="0 0 0 0 0 1"
              class="impedance_rot"/>
    <position name="left_x" site="left_palm" refsite="left_ref" gear="1 0 0 0 0 0"
              class="impedance_lin"/>
    <position name="left_y" site="left_palm" refsite="left_ref" gear="0 1 0 0 0 0"
              class="impedance_lin"/>
    <position name="left_z" site="left_palm" refsite="left_ref" gear="0 0 1 0 0 0"
              class="impedance_lin"/>
    <position name="left_rx" site="left_palm" refsite="left_ref" gear="0 0 0 1 0 0"
              class="impedance_rot"/>
    <position name="left_ry" site="left_palm" refsite="left_ref" gear="0 0 0 0 1 0"
              class="impedance_rot"/>
    <position name="left_rz" site="left_palm" refsite="left_ref" gear="0 0 0 0 0 1"
              class="impedance_rot"/>
  </actuator>
</mujoco>
