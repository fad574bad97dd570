<!--
  Walk scene (lfd_gym/Walk-v0, lfd_gym/WalkJoint-v0): the child humanoid stands on a flat floor
  in the walk home posture of Table II of the phase-transfer-sequence paper (torso roll 8 deg,
  hips turned out 48 deg; the environments set the joint angles at reset). The robot stands with
  its head above the world point (0.045, -0.13) m, at the front of the start cell s1 of the
  paper's state grid (x [-0.1, 0.5], y [-0.25, 0.25], z [0.5, 1.0] m, Fig. 9); +x is forward.
  Physics step 1.25 ms (four per 5 ms sensor sample). The floor's contact parameters take
  precedence over the robot's (priority): sliding friction 0.708, torsional friction 0.0285 m
  (condim 4: the stance foot resists spinning), a stiff contact (solref 0.01 s).
  A head position sensor (not part of the sensor trace) lets the environments check the state
  grid at every sensor sample.
-->
<mujoco model="child_humanoid_walk">
  <compiler angle="degree" autolimits="true"/>
  <option timestep="0.00125" integrator="implicitfast"/>
  <size memory="4M"/>
  <visual>
    <global offwidth="640" offheight="480"/>
  </visual>
  <include file="child_humanoid_defaults.xml"/>
  <asset>
    <texture name="grid" type="2d" builtin="checker" rgb1="0.2 0.3 0.4" rgb2="0.1 0.2 0.3"
             width="512" height="512"/>
    <material name="grid" texture="grid" texrepeat="8 8" reflectance="0.1"/>
  </asset>
  <worldbody>
    <light pos="0 0 3" dir="0 0 -1" directional="true"/>
    <geom name="floor" type="plane" size="3 3 0.1" material="grid" contype="0" conaffinity="1"
          condim="4" friction="0.708 0.0285 0.001" solref="0.01 1" priority="1"/>
    <camera name="side" pos="0.2 -2.2 0.7" xyaxes="1 0 0 0 0.1 1" mode="fixed"/>
    <camera name="front" pos="2.0 -0.17 0.8" xyaxes="0 1 0 -0.15 0 1" mode="fixed"/>
    <!-- Soles 1.95 cm below the frame origin (pelvis 0.55 m above the frame): feet on the floor. -->
    <frame name="robot_standing" pos="0.045 -0.1648 -0.0195">
      <include file="child_humanoid_body.xml"/>
    </frame>
  </worldbody>
  <include file="child_humanoid_actuators.xml"/>
  <sensor>
    <framepos name="head_pos" objtype="xbody" objname="head"/>
  </sensor>
</mujoco>
