<!--
  One light-weight arm with a five-fingered hand for lfd_gym/BoxLift-v0. The scene
  (box_lift.xml) is compiled by lfd_gym.envs.box_lift, which attaches this model twice with
  mujoco.MjSpec, with the name prefixes "right_" and "left_" (no MJCF is written in Python).

  Arm: seven revolute axes A1..A7 of a KUKA LWR 4+ (axes z, y, z, y, z, y, z at the straight
  pose, pointing up in this file's frame; box_lift.xml hangs it from above), link offsets (m):
  base to A2 0.310, A2 to A4 0.400, A4 to A6 0.390, A6 to the flange 0.078. Ranges (deg): A1, A3, A5, A7 +-170; A2, A4, A6 +-120. Torque limits
  (N m, joint attribute actuatorfrcrange, clamping the total actuator torque at each joint):
  A1, A2 176; A3, A4, A5 100; A6, A7 38. Link masses 2.7/2.7/2.7/2.7/1.7/1.6/0.3 kg (the
  LWR's 16 kg with the base). Gravity is compensated (gravcomp, the LWR's own gravity model).
  Each axis has a weak spring to the home posture (stiffness 0.3 N m/rad, springref set by the
  environment), the null-space posture of the 7-axis arm, and viscous damping 1 N m s/rad
  (reflected rotor inertia: armature 0.05 kg m^2).
  Arm links do not collide (contype 0); only the hand does.

  Hand (DLR/HIT-hand-II-like, 1.5 kg): a palm (box 0.090 x 0.084 x 0.028 m) and five fingers,
  each with three flexion joints mcp, pip, dip (ranges 0..80, 0..90, 0..70 deg) on capsules of
  radius 8.5 mm and segment lengths 45, 28, 22 mm (the thumb: 40, 28, 22 mm, along the palm's
  side edge from mid-palm, parallel to the fingers: a splayed thumb of the hanging hand would
  reach below the palm onto the table). Every joint is servoed by a position actuator (kp 3 N m/rad, kv 0.05
  N m s/rad, torque <= 1.5 N m); the environment maps one closure command per hand onto the 15
  targets. Site "palm" is the centre of the palm's contact face: its x axis points along the
  fingers, its z axis is the palm normal (towards a grasped object), y = z x x. The fingers
  flex towards +z. Site "ft" at the flange is the wrist force-torque sensor (the hand's
  subtree on link 7, sensor frame = flange frame, untared: it carries the hand's weight).

  Collision bits: hand geoms contype 2, conaffinity 5 (they touch the object, contype 1, and
  the table, contype 4; not each other).
-->
<mujoco model="lwr_dlr_hand">
  <compiler angle="degree" autolimits="true"/>
  <default>
    <default class="lwr">
      <joint type="hinge" damping="1" armature="0.05" stiffness="0.3"/>
      <geom type="capsule" contype="0" conaffinity="0" rgba="0.93 0.55 0.15 1" group="1"/>
      <default class="lwr_axis13">
        <joint range="-170 170"/>
      </default>
      <default class="lwr_axis12">
        <joint range="-120 120"/>
      </default>
    </default>
    <default class="hand">
      <geom contype="2" conaffinity="5" condim="3" friction="1.0 0.005 0.0001"
            solref="0.005 1" rgba="0.35 0.36 0.40 1"/>
      <joint type="hinge" axis="0 1 0" damping="0.05" armature="0.002"/>
      <position kp="3" kv="0.05" forcerange="-1.5 1.5"/>
      <default class="finger">
        <geom type="capsule" size="0.0085" mass="0.03" rgba="0.55 0.56 0.60 1"/>
      </default>
    </default>
  </default>
  <worldbody>
    <body name="base" childclass="lwr">
      <geom name="base" type="cylinder" size="0.07 0.055" pos="0 0 0.055" mass="2"/>
      <body name="link1" pos="0 0 0.11" gravcomp="1">
        <joint name="a1" axis="0 0 1" class="lwr_axis13" actuatorfrcrange="-176 176"/>
        <geom name="link1" fromto="0 0 0 0 0 0.2" size="0.065" mass="2.7"/>
        <body name="link2" pos="0 0 0.2" gravcomp="1">
          <joint name="a2" axis="0 1 0" class="lwr_axis12" actuatorfrcrange="-176 176"/>
          <geom name="link2" fromto="0 0 0 0 0 0.2" size="0.06" mass="2.7"/>
          <body name="link3" pos="0 0 0.2" gravcomp="1">
            <joint name="a3" axis="0 0 1" class="lwr_axis13" actuatorfrcrange="-100 100"/>
            <geom name="link3" fromto="0 0 0 0 0 0.2" size="0.06" mass="2.7"/>
            <body name="link4" pos="0 0 0.2" gravcomp="1">
              <joint name="a4" axis="0 -1 0" class="lwr_axis12" actuatorfrcrange="-100 100"/>
              <geom name="link4" fromto="0 0 0 0 0 0.2" size="0.055" mass="2.7"/>
              <body name="link5" pos="0 0 0.2" gravcomp="1">
                <joint name="a5" axis="0 0 1" class="lwr_axis13" actuatorfrcrange="-100 100"/>
                <geom name="link5" fromto="0 0 0 0 0 0.19" size="0.05" mass="1.7"/>
                <body name="link6" pos="0 0 0.19" gravcomp="1">
                  <joint name="a6" axis="0 1 0" class="lwr_axis12" actuatorfrcrange="-38 38"/>
                  <geom name="link6" type="sphere" size="0.055" mass="1.6"/>
                  <body name="link7" pos="0 0 0" gravcomp="1">
                    <joint name="a7" axis="0 0 1" class="lwr_axis13" actuatorfrcrange="-38 38"/>
                    <geom name="link7" type="cylinder" fromto="0 0 0.04 0 0 0.078" size="0.04"
                          mass="0.3"/>
                    <body name="hand" pos="0 0 0.078" childclass="hand" gravcomp="1">
                      <site name="ft" pos="0 0 0" size="0.01" group="4"/>
                      <geom name="wrist" type="cylinder" fromto="0 0 0 0 0 0.03" size="0.035"
                            mass="0.25" contype="0" conaffinity="0"/>
                      <geom name="palm" type="box" pos="0 0 0.075" size="0.014 0.042 0.045"
                            mass="0.8"/>
                      <site name="palm" pos="0.014 0 0.075" quat="0 0.70710678 0 0.70710678"
                            size="0.01" group="4"/>
                      <!-- four fingers on the palm's distal edge (index .. little) -->
                      <body name="index" pos="0 0.030 0.12" gravcomp="1">
                        <joint name="index_mcp" range="0 80"/>
                        <geom name="index_prox" class="finger" fromto="0 0 0 0 0 0.045"/>
                        <body name="index_mid" pos="0 0 0.045" gravcomp="1">
                          <joint name="index_pip" range="0 90"/>
                          <geom name="index_mid" class="finger" fromto="0 0 0 0 0 0.028"/>
                          <body name="index_dist" pos="0 0 0.028" gravcomp="1">
                            <joint name="index_dip" range="0 70"/>
                            <geom name="index_tip" class="finger" fromto="0 0 0 0 0 0.022"/>
                          </body>
                        </body>
                      </body>
                      <body name="middle" pos="0 0.010 0.12" gravcomp="1">
                        <joint name="middle_mcp" range="0 80"/>
                        <geom name="middle_prox" class="finger" fromto="0 0 0 0 0 0.045"/>
                        <body name="middle_mid" pos="0 0 0.045" gravcomp="1">
                          <joint name="middle_pip" range="0 90"/>
                          <geom name="middle_mid" class="finger" fromto="0 0 0 0 0 0.028"/>
                          <body name="middle_dist" pos="0 0 0.028" gravcomp="1">
                            <joint name="middle_dip" range="0 70"/>
                            <geom name="middle_tip" class="finger" fromto="0 0 0 0 0 0.022"/>
                          </body>
                        </body>
                      </body>
                      <body name="ring" pos="0 -0.010 0.12" gravcomp="1">
                        <joint name="ring_mcp" range="0 80"/>
                        <geom name="ring_prox" class="finger" fromto="0 0 0 0 0 0.045"/>
                        <body name="ring_mid" pos="0 0 0.045" gravcomp="1">
                          <joint name="ring_pip" range="0 90"/>
                          <geom name="ring_mid" class="finger" fromto="0 0 0 0 0 0.028"/>
                          <body name="ring_dist" pos="0 0 0.028" gravcomp="1">
                            <joint name="ring_dip" range="0 70"/>
                            <geom name="ring_tip" class="finger" fromto="0 0 0 0 0 0.022"/>
                          </body>
                        </body>
                      </body>
                      <body name="little" pos="0 -0.030 0.12" gravcomp="1">
                        <joint name="little_mcp" range="0 80"/>
                        <geom name="little_prox" class="finger" fromto="0 0 0 0 0 0.045"/>
                        <body name="little_mid" pos="0 0 0.045" gravcomp="1">
                          <joint name="little_pip" range="0 90"/>
                          <geom name="little_mid" class="finger" fromto="0 0 0 0 0 0.028"/>
                          <body name="little_dist" pos="0 0 0.028" gravcomp="1">
                            <joint name="little_dip" range="0 70"/>
                            <geom name="little_tip" class="finger" fromto="0 0 0 0 0 0.022"/>
                          </body>
                        </body>
                      </body>
                      <!-- thumb along the palm's side edge (palm y = +0.042), from mid-palm -->
                      <body name="thumb" pos="0 0.049 0.060" gravcomp="1">
                        <joint name="thumb_mcp" range="0 80"/>
                        <geom name="thumb_prox" class="finger" fromto="0 0 0 0 0 0.040"/>
                        <body name="thumb_mid" pos="0 0 0.040" gravcomp="1">
                          <joint name="thumb_pip" range="0 90"/>
                          <geom name="thumb_mid" class="finger" fromto="0 0 0 0 0 0.028"/>
                          <body name="thumb_dist" pos="0 0 0.028" gravcomp="1">
                            <joint name="thumb_dip" range="0 70"/>
                            <geom name="thumb_tip" class="finger" fromto="0 0 0 0 0 0.022"/>
                          </body>
                        </body>
                      </body>
                    </body>
                  </body>
                </body>
              </body>
            </body>
          </body>
        </body>
      </body>
    </body>
  </worldbody>
  <actuator>
    <position name="thumb_mcp" joint="thumb_mcp" class="hand"/>
    <position name="thumb_pip" joint="thumb_pip" class="hand"/>
    <position name="thumb_dip" joint="thumb_dip" class="hand"/>
    <position name="index_mcp" joint="index_mcp" class="hand"/>
    <position name="index_pip" joint="index_pip" class="hand"/>
    <position name="index_dip" joint="index_dip" class="hand"/>
    <position name="middle_mcp" joint="middle_mcp" class="hand"/>
    <position name="middle_pip" joint="middle_pip" class="hand"/>
    <position name="middle_dip" joint="middle_dip" class="hand"/>
    <position name="ring_mcp" joint="ring_mcp" class="hand"/>
    <position name="ring_pip" joint="ring_pip" class="hand"/>
    <position name="ring_dip" joint="ring_dip" class="hand"/>
    <position name="little_mcp" joint="little_mcp" class="hand"/>
    <position name="little_pip" joint="little_pip" class="hand"/>
    <position name="little_dip" joint="little_dip" class="hand"/>
  </actuator>
  <sensor>
    <jointpos name="enc_a1" joint="a1"/>
    <jointpos name="enc_a2" joint="a2"/>
    <jointpos name="enc_a3" joint="a3"/>
    <jointpos name="enc_a4" joint="a4"/>
    <jointpos name="enc_a5" joint="a5"/>
    <jointpos name="enc_a6" joint="a6"/>
    <jointpos name="enc_a7" joint="a7"/>
    <jointpos name="enc_thumb_mcp" joint="thumb_mcp"/>
    <jointpos name="enc_thumb_pip" joint="thumb_pip"/>
    <jointpos name="enc_thumb_dip" joint="thumb_dip"/>
    <jointpos name="enc_index_mcp" joint="index_mcp"/>
    <jointpos name="enc_index_pip" joint="index_pip"/>
    <jointpos name="enc_index_dip" joint="index_dip"/>
    <jointpos name="enc_middle_mcp" joint="middle_mcp"/>
    <jointpos name="enc_middle_pip" joint="middle_pip"/>
    <jointpos name="enc_middle_dip" joint="middle_dip"/>
    <jointpos name="enc_ring_mcp" joint="ring_mcp"/>
    <jointpos name="enc_ring_pip" joint="ring_pip"/>
    <jointpos name="enc_ring_dip" joint="ring_dip"/>
    <jointpos name="enc_little_mcp" joint="little_mcp"/>
    <jointpos name="enc_little_pip" joint="little_pip"/>
    <jointpos name="enc_little_dip" joint="little_dip"/>
    <jointactuatorfrc name="tau_thumb_mcp" joint="thumb_mcp"/>
    <jointactuatorfrc name="tau_thumb_pip" joint="thumb_pip"/>
    <jointactuatorfrc name="tau_thumb_dip" joint="thumb_dip"/>
    <jointactuatorfrc name="tau_index_mcp" joint="index_mcp"/>
    <jointactuatorfrc name="tau_index_pip" joint="index_pip"/>
    <jointactuatorfrc name="tau_index_dip" joint="index_dip"/>
    <jointactuatorfrc name="tau_middle_mcp" joint="middle_mcp"/>
    <jointactuatorfrc name="tau_middle_pip" joint="middle_pip"/>
    <jointactuatorfrc name="tau_middle_dip" joint="middle_dip"/>
    <jointactuatorfrc name="tau_ring_mcp" joint="ring_mcp"/>
    <jointactuatorfrc name="tau_ring_pip" joint="ring_pip"/>
    <jointactuatorfrc name="tau_ring_dip" joint="ring_dip"/>
    <jointactuatorfrc name="tau_little_mcp" joint="little_mcp"/>
    <jointactuatorfrc name="tau_little_pip" joint="little_pip"/>
    <jointactuatorfrc name="tau_little_dip" joint="little_dip"/>
    <force name="wrist_force" site="ft"/>
    <torque name="wrist_torque" site="ft"/>
  </sensor>
</mujoco>
