<!--
  Sit-up scene (lfd_gym/SitUp-v0, lfd_gym/SitUpJoint-v0): the child humanoid lies supine on a
  bed 0.30 m high, head towards -x, ankles strapped to the bed (weld constraints holding each foot
  at its initial pose). Physics step 1 ms; the environments read the sensors every 5 ms.
-->
<mujoco model="child_humanoid_sit_up">
  <compiler angle="degree" autolimits="true"/>
  <option timestep="0.001" integrator="implicitfast"/>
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
    <geom name="floor" type="plane" size="3 3 0.1" material="grid" contype="0" conaffinity="1"/>
    <geom name="bed" type="box" pos="0 0 0.15" size="0.68 0.35 0.15" rgba="0.55 0.45 0.35 1"
          contype="0" conaffinity="1" friction="1.0 0.02 0.001"/>
    <camera name="side" pos="0.1 -2.0 0.8" xyaxes="1 0 0 0 0.2 1" mode="fixed"/>
    <frame name="robot_lying" pos="0.52 0 0.385" euler="0 -90 0">
      <include file="child_humanoid_body.xml"/>
    </frame>
  </worldbody>
  <equality>
    <weld name="l_ankle_strap" body1="l_foot"/>
    <weld name="r_ankle_strap" body1="r_foot"/>
  </equality>
  <include file="child_humanoid_actuators.xml"/>
</mujoco>
