<!--
  Artificial apple tree with one apple (included inside <worldbody>; the floor is at z = -0.3).
  The trunk and branches are static; the "twig" that carries the apple is a mocap body the
  environment moves to the randomised stem position on reset (its z axis is the stem
  direction). The apple (radius 0.04 m, 0.2 kg) is a free body; its stem (0.03 m, along the
  apple's z axis) is part of it, and site "stem_top" marks the stem-branch junction. The
  equality "stem" (apple_reach.xml) welds the apple to the twig at that junction; the
  environment breaks it when the junction load exceeds its thresholds. "stem_stub" (hidden)
  shows a stem left on the twig after it was torn out of the fruit.
  The apple touches only the gripper and the floor (contype 4, conaffinity 2), not the tree.
-->
<mujoco>
  <body name="tree" pos="1.32 0.3 -0.3">
    <geom name="trunk" type="capsule" fromto="0 0 0 0 0 1.55" size="0.07" contype="0"
          conaffinity="2" rgba="0.42 0.3 0.2 1"/>
    <geom name="branch_main" type="capsule" fromto="0 0 1.5 -0.3 -0.75 1.58" size="0.025"
          contype="0" conaffinity="2" rgba="0.42 0.3 0.2 1"/>
    <geom name="branch_upper" type="capsule" fromto="0 0 1.4 -0.2 0.25 1.75" size="0.02"
          contype="0" conaffinity="2" rgba="0.42 0.3 0.2 1"/>
    <geom name="leaf_0" type="ellipsoid" pos="-0.25 -0.55 1.62" size="0.06 0.03 0.005"
          euler="20 10 30" contype="0" conaffinity="0" rgba="0.2 0.55 0.2 1"/>
    <geom name="leaf_1" type="ellipsoid" pos="-0.12 -0.3 1.6" size="0.06 0.03 0.005"
          euler="-15 5 70" contype="0" conaffinity="0" rgba="0.25 0.6 0.22 1"/>
    <geom name="leaf_2" type="ellipsoid" pos="-0.18 0.2 1.72" size="0.06 0.03 0.005"
          euler="10 -20 -40" contype="0" conaffinity="0" rgba="0.2 0.5 0.2 1"/>
  </body>
  <body name="twig" mocap="true" pos="0.9 0 0.92">
    <geom name="twig" type="capsule" fromto="0 0 0 0 0 0.16" size="0.006" contype="0"
          conaffinity="2" rgba="0.45 0.32 0.2 1"/>
    <geom name="stem_stub" type="capsule" fromto="0 0 -0.02 0 0 0" size="0.003" contype="0"
          conaffinity="0" rgba="0.35 0.5 0.15 0"/>
  </body>
  <body name="apple" pos="0.9 0 0.85">
    <freejoint name="apple"/>
    <geom name="apple" type="sphere" size="0.04" mass="0.2" contype="4" conaffinity="2"
          condim="6" friction="1.0 0.01 0.002" solref="0.005 1" rgba="0.78 0.08 0.1 1"/>
    <geom name="stem" type="capsule" fromto="0 0 0.038 0 0 0.07" size="0.003" mass="0.001"
          contype="0" conaffinity="0" rgba="0.35 0.5 0.15 1"/>
    <site name="apple_centre" pos="0 0 0"/>
    <site name="stem_top" pos="0 0 0.07"/>
  </body>
</mujoco>
