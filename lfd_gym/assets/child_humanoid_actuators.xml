<!--
  Child humanoid actuators and internal sensors (included at the top level of a scene).
  One position actuator per hinge (ctrl = target angle, rad; torque-limited by its class),
  a joint encoder per hinge, six-axis force-torque at the four limb roots and a head IMU.
-->
<mujoco>
  <actuator>
    <position name="torso_pitch" joint="torso_pitch" class="torso_act" inheritrange="1"/>
    <position name="torso_roll" joint="torso_roll" class="torso_act" inheritrange="1"/>
    <position name="torso_yaw" joint="torso_yaw" class="torso_act" inheritrange="1"/>
    <position name="neck_pitch" joint="neck_pitch" class="neck_act" inheritrange="1"/>
    <position name="neck_roll" joint="neck_roll" class="neck_act" inheritrange="1"/>
    <position name="neck_yaw" joint="neck_yaw" class="neck_act" inheritrange="1"/>
    <position name="l_shoulder_pitch" joint="l_shoulder_pitch" class="shoulder_act" inheritrange="1"/>
    <position name="l_shoulder_roll" joint="l_shoulder_roll" class="shoulder_act" inheritrange="1"/>
    <position name="l_shoulder_yaw" joint="l_shoulder_yaw" class="shoulder_act" inheritrange="1"/>
    <position name="l_elbow" joint="l_elbow" class="elbow_act" inheritrange="1"/>
    <position name="r_shoulder_pitch" joint="r_shoulder_pitch" class="shoulder_act" inheritrange="1"/>
    <position name="r_shoulder_roll" joint="r_shoulder_roll" class="shoulder_act" inheritrange="1"/>
    <position name="r_shoulder_yaw" joint="r_shoulder_yaw" class="shoulder_act" inheritrange="1"/>
    <position name="r_elbow" joint="r_elbow" class="elbow_act" inheritrange="1"/>
    <position name="l_hip_pitch" joint="l_hip_pitch" class="hip_act" inheritrange="1"/>
    <position name="l_hip_roll" joint="l_hip_roll" class="hip_act" inheritrange="1"/>
    <position name="l_hip_yaw" joint="l_hip_yaw" class="hip_act" inheritrange="1"/>
    <position name="l_knee" joint="l_knee" class="knee_act" inheritrange="1"/>
    <position name="l_ankle_pitch" joint="l_ankle_pitch" class="ankle_act" inheritrange="1"/>
    <position name="l_ankle_roll" joint="l_ankle_roll" class="ankle_act" inheritrange="1"/>
    <position name="r_hip_pitch" joint="r_hip_pitch" class="hip_act" inheritrange="1"/>
    <position name="r_hip_roll" joint="r_hip_roll" class="hip_act" inheritrange="1"/>
    <position name="r_hip_yaw" joint="r_hip_yaw" class="hip_act" inheritrange="1"/>
    <position name="r_knee" joint="r_knee" class="knee_act" inheritrange="1"/>
    <position name="r_ankle_pitch" joint="r_ankle_pitch" class="ankle_act" inheritrange="1"/>
    <position name="r_ankle_roll" joint="r_ankle_roll" class="ankle_act" inheritrange="1"/>
  </actuator>
  <sensor>
    <jointpos name="enc_torso_pitch" joint="torso_pitch"/>
    <jointpos name="enc_torso_roll" joint="torso_roll"/>
    <jointpos name="enc_torso_yaw" joint="torso_yaw"/>
    <jointpos name="enc_neck_pitch" joint="neck_pitch"/>
    <jointpos name="enc_neck_roll" joint="neck_roll"/>
    <jointpos name="enc_neck_yaw" joint="neck_yaw"/>
    <jointpos name="enc_l_shoulder_pitch" joint="l_shoulder_pitch"/>
    <jointpos name="enc_l_shoulder_roll" joint="l_shoulder_roll"/>
    <jointpos name="enc_l_shoulder_yaw" joint="l_shoulder_yaw"/>
    <jointpos name="enc_l_elbow" joint="l_elbow"/>
    <jointpos name="enc_r_shoulder_pitch" joint="r_shoulder_pitch"/>
    <jointpos name="enc_r_shoulder_roll" joint="r_shoulder_roll"/>
    <jointpos name="enc_r_shoulder_yaw" joint="r_shoulder_yaw"/>
    <jointpos name="enc_r_elbow" joint="r_elbow"/>
    <jointpos name="enc_l_hip_pitch" joint="l_hip_pitch"/>
    <jointpos name="enc_l_hip_roll" joint="l_hip_roll"/>
    <jointpos name="enc_l_hip_yaw" joint="l_hip_yaw"/>
    <jointpos name="enc_l_knee" joint="l_knee"/>
    <jointpos name="enc_l_ankle_pitch" joint="l_ankle_pitch"/>
    <jointpos name="enc_l_ankle_roll" joint="l_ankle_roll"/>
    <jointpos name="enc_r_hip_pitch" joint="r_hip_pitch"/>
    <jointpos name="enc_r_hip_roll" joint="r_hip_roll"/>
    <jointpos name="enc_r_hip_yaw" joint="r_hip_yaw"/>
    <jointpos name="enc_r_knee" joint="r_knee"/>
    <jointpos name="enc_r_ankle_pitch" joint="r_ankle_pitch"/>
    <jointpos name="enc_r_ankle_roll" joint="r_ankle_roll"/>
    <force name="l_arm_force" site="l_arm_ft"/>
    <torque name="l_arm_torque" site="l_arm_ft"/>
    <force name="r_arm_force" site="r_arm_ft"/>
    <torque name="r_arm_torque" site="r_arm_ft"/>
    <force name="l_leg_force" site="l_leg_ft"/>
    <torque name="l_leg_torque" site="l_leg_ft"/>
    <force name="r_leg_force" site="r_leg_ft"/>
    <torque name="r_leg_torque" site="r_leg_ft"/>
    <framequat name="head_quat" objtype="site" objname="head_imu"/>
    <gyro name="head_gyro" site="head_imu"/>
    <accelerometer name="head_accel" site="head_imu"/>
  </sensor>
</mujoco>
