<!--
  Six-axis industrial arm: servos and internal sensors (included at the top level of a scene).
  Axis servos are integrated-velocity actuators: ctrl = joint velocity (rad/s, within the UP6's
  axis speeds), act = the position reference, force = kp (act - q) - kv qdot, limited to the
  joint range. Each finger has the same kind of servo (ctrl = finger velocity, m/s; act = the
  reference offset of its inner face from the gripper centre), force-limited to 25 N.
  Sensors: six joint encoders, two finger encoders, wrist force-torque, the clock.
-->
<mujoco>
  <actuator>
    <intvelocity name="s" joint="s" class="arm_major" ctrlrange="-2.44 2.44"/>
    <intvelocity name="l" joint="l" class="arm_major" ctrlrange="-2.79 2.79"/>
    <intvelocity name="u" joint="u" class="arm_major" ctrlrange="-2.97 2.97"/>
    <intvelocity name="r" joint="r" class="arm_wrist" ctrlrange="-5.85 5.85"/>
    <intvelocity name="b" joint="b" class="arm_wrist" ctrlrange="-5.93 5.93"/>
    <intvelocity name="t" joint="t" class="arm_wrist" ctrlrange="-8.73 8.73"/>
    <intvelocity name="finger_left" joint="finger_left" class="finger"/>
    <intvelocity name="finger_right" joint="finger_right" class="finger"/>
  </actuator>
  <sensor>
    <jointpos name="enc_s" joint="s"/>
    <jointpos name="enc_l" joint="l"/>
    <jointpos name="enc_u" joint="u"/>
    <jointpos name="enc_r" joint="r"/>
    <jointpos name="enc_b" joint="b"/>
    <jointpos name="enc_t" joint="t"/>
    <jointpos name="enc_finger_left" joint="finger_left"/>
    <jointpos name="enc_finger_right" joint="finger_right"/>
    <force name="wrist_force" site="wrist_ft"/>
    <torque name="wrist_torque" site="wrist_ft"/>
    <!-- The controller's clock (s): recorded with each sample, not part of the trace. -->
    <clock name="clock"/>
  </sensor>
</mujoco>
