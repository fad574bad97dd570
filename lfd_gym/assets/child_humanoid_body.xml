<!--
  Child humanoid body tree (included inside a <frame> of a scene's worldbody).
  About 1.04 m tall standing (sole to crown) and 21.6 kg, 26 actuated hinges with the iCub-like
  joint set used by the phase-transfer-sequence paper. Standing frame: x forward, y left, z up,
  pelvis origin 0.55 m above the soles.
  Sign conventions (all degrees at the joint):
    torso_pitch > 0 leans the chest forward;  hip_pitch > 0 flexes the thigh forward;
    shoulder_pitch < 0 raises the arm forward; elbow > 0 flexes;  knee > 0 flexes;
    *_roll > 0 abducts the limb;  hip_yaw > 0 rotates the leg outwards (toes out).
  Force-torque sites sit at the four limb roots, the IMU site in the head.
-->
<mujoco>
  <body name="pelvis" pos="0 0 0.55" childclass="child">
    <freejoint name="root"/>
    <inertial pos="0 0 0" mass="3.0" diaginertia="0.012 0.010 0.012"/>
    <geom name="pelvis" class="shell" type="capsule" fromto="0 -0.075 0 0 0.075 0" size="0.075"
          mass="0"/>
    <body name="chest" pos="0 0 0.05">
      <joint name="torso_pitch" axis="0 1 0" range="-20 70"/>
      <joint name="torso_roll" axis="1 0 0" range="-30 30"/>
      <joint name="torso_yaw" axis="0 0 1" range="-50 50"/>
      <geom name="waist" type="capsule" fromto="0 0 0.02 0 0 0.16" size="0.075" mass="3.5"/>
      <geom name="chest" class="shell" type="capsule" fromto="0 -0.08 0.17 0 0.08 0.17"
            size="0.065" mass="2.5"/>
      <body name="head" pos="0 0 0.25">
        <joint name="neck_pitch" axis="0 1 0" range="-40 30"/>
        <joint name="neck_roll" axis="1 0 0" range="-30 30"/>
        <joint name="neck_yaw" axis="0 0 1" range="-45 45"/>
        <geom name="neck" type="capsule" fromto="0 0 0 0 0 0.04" size="0.03" mass="0.3"/>
        <geom name="head" class="shell" type="sphere" pos="0.01 0 0.1" size="0.09" mass="1.7"/>
        <site name="head_imu" pos="0.01 0 0.1"/>
        <camera name="eyes" pos="0.09 0 0.11" xyaxes="0 -1 0 0 0 1"/>
      </body>
      <body name="l_upper_arm" pos="0 0.13 0.19">
        <site name="l_arm_ft" pos="0 0 0"/>
        <joint name="l_shoulder_pitch" axis="0 1 0" range="-95 40"/>
        <joint name="l_shoulder_roll" axis="1 0 0" range="-5 120"/>
        <joint name="l_shoulder_yaw" axis="0 0 1" range="-40 80"/>
        <geom name="l_upper_arm" type="capsule" fromto="0 0 -0.01 0 0 -0.15" size="0.035"
              mass="1.0"/>
        <body name="l_forearm" pos="0 0 -0.16">
          <joint name="l_elbow" axis="0 -1 0" range="0 100"/>
          <geom name="l_forearm" type="capsule" fromto="0 0 0 0 0 -0.12" size="0.03" mass="0.45"/>
          <geom name="l_hand" class="shell" type="sphere" pos="0 0 -0.155" size="0.035"
                mass="0.15"/>
          <site name="l_grip" pos="0 0 -0.1"/>
        </body>
      </body>
      <body name="r_upper_arm" pos="0 -0.13 0.19">
        <site name="r_arm_ft" pos="0 0 0"/>
        <joint name="r_shoulder_pitch" axis="0 1 0" range="-95 40"/>
        <joint name="r_shoulder_roll" axis="-1 0 0" range="-5 120"/>
        <joint name="r_shoulder_yaw" axis="0 0 -1" range="-40 80"/>
        <geom name="r_upper_arm" type="capsule" fromto="0 0 -0.01 0 0 -0.15" size="0.035"
              mass="1.0"/>
        <body name="r_forearm" pos="0 0 -0.16">
          <joint name="r_elbow" axis="0 -1 0" range="0 100"/>
          <geom name="r_forearm" type="capsule" fromto="0 0 0 0 0 -0.12" size="0.03" mass="0.45"/>
          <geom name="r_hand" class="shell" type="sphere" pos="0 0 -0.155" size="0.035"
                mass="0.15"/>
          <site name="r_grip" pos="0 0 -0.1"/>
        </body>
      </body>
    </body>
    <body name="l_thigh" pos="0 0.07 -0.05">
      <site name="l_leg_ft" pos="0 0 0"/>
      <joint name="l_hip_pitch" axis="0 -1 0" range="-30 100"/>
      <joint name="l_hip_roll" axis="1 0 0" range="-20 45"/>
      <joint name="l_hip_yaw" axis="0 0 1" range="-20 60"/>
      <geom name="l_thigh" type="capsule" fromto="0 0 -0.02 0 0 -0.2" size="0.05" mass="2.0"/>
      <body name="l_shin" pos="0 0 -0.22">
        <joint name="l_knee" axis="0 1 0" range="0 120"/>
        <geom name="l_shin" type="capsule" fromto="0 0 -0.01 0 0 -0.19" size="0.04" mass="1.2"/>
        <body name="l_foot" pos="0 0 -0.22">
          <joint name="l_ankle_pitch" axis="0 -1 0" range="-30 30"/>
          <joint name="l_ankle_roll" axis="1 0 0" range="-20 20"/>
          <geom name="l_foot" class="shell" type="box" pos="0.025 0 -0.02" size="0.07 0.035 0.02"
                mass="0.5"/>
          <site name="l_sole" pos="0.025 0 -0.04"/>
        </body>
      </body>
    </body>
    <body name="r_thigh" pos="0 -0.07 -0.05">
      <site name="r_leg_ft" pos="0 0 0"/>
      <joint name="r_hip_pitch" axis="0 -1 0" range="-30 100"/>
      <joint name="r_hip_roll" axis="-1 0 0" range="-20 45"/>
      <joint name="r_hip_yaw" axis="0 0 -1" range="-20 60"/>
      <geom name="r_thigh" type="capsule" fromto="0 0 -0.02 0 0 -0.2" size="0.05" mass="2.0"/>
      <body name="r_shin" pos="0 0 -0.22">
        <joint name="r_knee" axis="0 1 0" range="0 120"/>
        <geom name="r_shin" type="capsule" fromto="0 0 -0.01 0 0 -0.19" size="0.04" mass="1.2"/>
        <body name="r_foot" pos="0 0 -0.22">
          <joint name="r_ankle_pitch" axis="0 -1 0" range="-30 30"/>
          <joint name="r_ankle_roll" axis="-1 0 0" range="-20 20"/>
          <geom name="r_foot" class="shell" type="box" pos="0.025 0 -0.02" size="0.07 0.035 0.02"
                mass="0.5"/>
          <site name="r_sole" pos="0.025 0 -0.04"/>
        </body>
      </body>
    </body>
  </body>
</mujoco>
