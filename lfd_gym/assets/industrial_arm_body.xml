<!--
  Six-axis industrial arm of the Motoman UP6's size (included inside <worldbody>).
  Kinematics (m, at the zero pose: upper arm vertical, forearm horizontal along +x):
    S (turn, z)  at the base origin          L (lower arm, y) at (0.150, 0, 0.450)
    U (upper arm, y) 0.570 above L           R (wrist roll, x) 0.155 above U, forearm along +x
    B (wrist bend, y) 0.640 in front of U     T (flange roll, x), flange 0.095 in front of B
  so the wrist centre reaches 0.150 + 0.570 + |(0.640, 0.155)| = 1.38 m from the S axis (the
  UP6: 1.373 m). Ranges follow the UP6 (deg): S +-170, L -90..155, U -170..190, R +-180,
  B +-135, T +-350. Masses 30/20/15/8/3/1 kg (base fixed), gravity compensated as an industrial
  servo's feed-forward does (gravcomp). A two-finger parallel gripper sits on the flange with a
  six-axis force-torque sensor between them; site "grasp" is the centre between the fingers:
  its z axis is the approach direction, its y axis the closing direction, its x axis "up".
  Positive L leans the lower arm forward, positive U and B tilt forearm and gripper down.
-->
<mujoco>
  <body name="arm_base" childclass="arm">
    <geom name="base" type="cylinder" pos="0 0 0.11" size="0.17 0.11" class="arm_shell"/>
    <body name="s_link" pos="0 0 0.22" gravcomp="1">
      <joint name="s" axis="0 0 1" range="-170 170" class="arm_major"/>
      <geom name="s_link" type="cylinder" pos="0.04 0 0.09" size="0.14 0.09" mass="30"/>
      <body name="l_link" pos="0.15 0 0.23" gravcomp="1">
        <joint name="l" axis="0 1 0" range="-90 155" class="arm_major"/>
        <geom name="l_hub" type="cylinder" fromto="0 -0.1 0 0 0.1 0" size="0.1" mass="4"/>
        <geom name="l_link" fromto="0 0 0 0 0 0.57" size="0.075" mass="16"/>
        <body name="u_link" pos="0 0 0.57" gravcomp="1">
          <joint name="u" axis="0 1 0" range="-170 190" class="arm_major"/>
          <geom name="u_hub" type="cylinder" fromto="0 -0.09 0 0 0.09 0" size="0.09" mass="5"/>
          <geom name="u_link" fromto="-0.1 0 0.155 0.25 0 0.155" size="0.07" mass="10"/>
          <body name="r_link" pos="0.25 0 0.155" gravcomp="1">
            <joint name="r" axis="1 0 0" range="-180 180" class="arm_wrist"/>
            <geom name="r_link" fromto="0 0 0 0.34 0 0" size="0.055" mass="8" class="arm_shell"/>
            <body name="b_link" pos="0.39 0 0" gravcomp="1">
              <joint name="b" axis="0 1 0" range="-135 135" class="arm_wrist"/>
              <geom name="b_link" type="cylinder" fromto="0 -0.055 0 0 0.055 0" size="0.05"
                    mass="3"/>
              <body name="t_link" pos="0.06 0 0" gravcomp="1">
                <joint name="t" axis="1 0 0" range="-350 350" class="arm_wrist"/>
                <geom name="flange" type="cylinder" fromto="0 0 0 0.035 0 0" size="0.04"
                      mass="1" class="arm_shell"/>
                <body name="gripper" pos="0.035 0 0" gravcomp="1">
                  <site name="wrist_ft" pos="0 0 0"/>
                  <geom name="palm" type="box" pos="0.015 0 0" size="0.015 0.075 0.025"
                        mass="0.8" rgba="0.3 0.3 0.32 1"/>
                  <site name="grasp" pos="0.085 0 0" xyaxes="0 0 1 0 -1 0"/>
                  <body name="finger_left" pos="0.03 0 0" gravcomp="1">
                    <joint name="finger_left" class="finger" range="0.01 0.062"/>
                    <geom name="finger_left" class="finger" pos="0.05 0.006 0"
                          size="0.05 0.006 0.015" mass="0.05"/>
                  </body>
                  <body name="finger_right" pos="0.03 0 0" gravcomp="1">
                    <joint name="finger_right" class="finger" axis="0 -1 0" range="0.01 0.062"/>
                    <geom name="finger_right" class="finger" pos="0.05 -0.006 0"
                          size="0.05 0.006 0.015" mass="0.05"/>
                  </body>
                </body>
              </body>
            </body>
          </body>
        </body>
      </body>
    </body>
  </body>
</mujoco>
