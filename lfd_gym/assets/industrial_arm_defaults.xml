<!--
  Six-axis industrial arm (Motoman UP6 size and reach): shared defaults, included at the top
  level of a scene. Units: m, kg, s; the scene compiler reads joint ranges in degrees.
  Collision bits: arm and gripper geoms have contype 2 (they touch the tree and the apple, not
  each other); the tree has conaffinity 2; the apple contype 4 / conaffinity 2; the floor
  conaffinity 4 (only the apple lands on it).
-->
<mujoco>
  <default>
    <default class="arm">
      <joint type="hinge" limited="true" damping="20" armature="1.0" frictionloss="1"/>
      <geom type="capsule" contype="2" conaffinity="0" condim="3" friction="1.0 0.005 0.0001"
            rgba="0.16 0.33 0.62 1"/>
      <site type="sphere" size="0.01" rgba="1 0.3 0.3 0.6" group="4"/>
      <!-- Servo of each axis: the ctrl is a joint velocity (rad/s) that the controller
           integrates into the position reference (act), held within the joint range. -->
      <intvelocity forcelimited="true" ctrllimited="true" inheritrange="1"/>
      <default class="arm_major">
        <joint armature="2.0" damping="40"/>
        <intvelocity kp="20000" kv="1200" forcerange="-2000 2000"/>
      </default>
      <default class="arm_wrist">
        <joint armature="0.3" damping="4" frictionloss="0.2"/>
        <intvelocity kp="2500" kv="80" forcerange="-200 200"/>
      </default>
      <default class="arm_shell">
        <geom rgba="0.85 0.86 0.88 1"/>
      </default>
      <default class="finger">
        <joint type="slide" axis="0 1 0" damping="10" armature="0.01" frictionloss="0"/>
        <geom type="box" friction="1.2 0.01 0.0001" solref="0.005 1" rgba="0.2 0.2 0.22 1"/>
        <!-- ctrl = finger velocity (m/s, + opens); a blocked finger squeezes with <= 25 N. -->
        <intvelocity kp="1500" kv="15" forcerange="-25 25" ctrlrange="-0.1 0.1"/>
      </default>
    </default>
  </default>
</mujoco>
