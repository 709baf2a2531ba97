<!-- Round-nut assembly: same table and pegs as the square task; a round nut whose ring is an octagon of
     eight boxes (inner apothem 0.0312 m: about 11 mm clearance around the 0.02 m radius peg) with a handle. -->
<mujoco model="skillchain_nut_round">
  <include file="common.xml"/>
  <include file="panda.xml"/>
  <include file="pegs.xml"/>
  <worldbody>
    <body name="nut" pos="-0.11 -0.15 0.83">
      <freejoint name="nut_joint"/>
      <geom class="nut" name="nut_wall0" pos="0.04245 0.00000 0" euler="0 0 0.000000" size="0.01125 0.0225 0.01"/>
      <geom class="nut" name="nut_wall1" pos="0.03002 0.03002 0" euler="0 0 0.785398" size="0.01125 0.0225 0.01"/>
      <geom class="nut" name="nut_wall2" pos="0.00000 0.04245 0" euler="0 0 1.570796" size="0.01125 0.0225 0.01"/>
      <geom class="nut" name="nut_wall3" pos="-0.03002 0.03002 0" euler="0 0 2.356194" size="0.01125 0.0225 0.01"/>
      <geom class="nut" name="nut_wall4" pos="-0.04245 0.00000 0" euler="0 0 3.141593" size="0.01125 0.0225 0.01"/>
      <geom class="nut" name="nut_wall5" pos="-0.03002 -0.03002 0" euler="0 0 3.926991" size="0.01125 0.0225 0.01"/>
      <geom class="nut" name="nut_wall6" pos="-0.00000 -0.04245 0" euler="0 0 4.712389" size="0.01125 0.0225 0.01"/>
      <geom class="nut" name="nut_wall7" pos="0.03002 -0.03002 0" euler="0 0 5.497787" size="0.01125 0.0225 0.01"/>
      <geom class="nut" name="nut_handle" pos="0.06 0 0" size="0.02525 0.015875 0.01"/>
      <site name="nut_handle" pos="0.06 0 0" size="0.005" group="2"/>
      <site name="nut_center" pos="0 0 0" size="0.005" group="2"/>
    </body>
  </worldbody>
</mujoco>
