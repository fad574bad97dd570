<!--
  Child humanoid: shared defaults (included at the top level of a scene).
  Units: m, kg, s, rad internally; the scene compiler uses degrees for joint ranges.
-->
<mujoco>
  <default>
    <default class="child">
      <joint type="hinge" damping="0.6" armature="0.01" limited="true" frictionloss="0.02"/>
      <geom type="capsule" contype="1" conaffinity="0" condim="3" friction="1.0 0.02 0.001"
            solref="0.01 1" rgba="0.75 0.78 0.82 1"/>
      <site type="sphere" size="0.01" rgba="1 0.3 0.3 0.6" group="4"/>
      <position dampratio="1" forcelimited="true" ctrllimited="true"/>
      <default class="shell">
        <geom rgba="0.25 0.28 0.34 1"/>
      </default>
      <!-- Torque limits (N m) and stiffness (N m / rad) of a small electric robot. -->
      <default class="torso_act"><position kp="150" forcerange="-36 36"/></default>
      <default class="neck_act"><position kp="12" forcerange="-5 5"/></default>
      <default class="shoulder_act"><position kp="40" forcerange="-18 18"/></default>
      <default class="elbow_act"><position kp="15" forcerange="-8 8"/></default>
      <default class="hip_act"><position kp="130" forcerange="-38 38"/></default>
      <default class="knee_act"><position kp="110" forcerange="-30 30"/></default>
      <default class="ankle_act"><position kp="70" forcerange="-20 20"/></default>
    </default>
  </default>
</mujoco>
