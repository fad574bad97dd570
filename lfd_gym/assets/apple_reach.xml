<!--
  Apple reach-to-grasp scene (lfd_gym/AppleReach-v0): a six-axis industrial arm of the Motoman
  UP6's size on a 0.30 m pedestal, its base at the origin (robot-base frame = world frame, x
  towards the tree, z up; the floor is at z = -0.30 m), with a two-finger gripper, in front of
  an artificial apple tree; the apple hangs from a twig by a breakable stem (weld "stem").
  Physics step 1 ms; the environment reads the sensors every 5 ms.
-->
<mujoco model="apple_reach">
  <compiler angle="degree" autolimits="true"/>
  <option timestep="0.001" integrator="implicitfast" cone="elliptic"/>
  <size memory="2M"/>
  <visual>
    <global offwidth="640" offheight="480"/>
  </visual>
  <include file="industrial_arm_defaults.xml"/>
  <asset>
    <texture name="grid" type="2d" builtin="checker" rgb1="0.32 0.34 0.36" rgb2="0.26 0.28 0.3"
             width="512" height="512"/>
    <material name="grid" texture="grid" texrepeat="6 6" reflectance="0.05"/>
  </asset>
  <worldbody>
    <light pos="0.5 -1 3" dir="0 0.3 -1" directional="true"/>
    <geom name="floor" type="plane" pos="0 0 -0.3" size="3 3 0.1" material="grid" contype="0"
          conaffinity="4"/>
    <geom name="pedestal" type="box" pos="0 0 -0.15" size="0.22 0.22 0.15" contype="0"
          conaffinity="0" rgba="0.35 0.35 0.37 1"/>
    <camera name="side" pos="0.5 -2.1 1.05" xyaxes="1 0 0 0 0.15 1" mode="fixed"/>
    <camera name="behind" pos="-0.9 -0.6 1.4" xyaxes="0.55 -0.84 0 0.3 0.2 0.93" mode="fixed"/>
    <include file="industrial_arm_body.xml"/>
    <include file="apple_tree.xml"/>
  </worldbody>
  <equality>
    <!-- The stem-branch junction: apple held at the twig, anchored at the stem top. -->
    <weld name="stem" body1="twig" body2="apple" anchor="0 0 0.07" relpose="0 0 0 1 0 0 0"
          solref="0.01 1"/>
  </equality>
  <contact>
    <exclude body1="apple" body2="twig"/>
  </contact>
  <include file="industrial_arm_actuators.xml"/>
</mujoco>
