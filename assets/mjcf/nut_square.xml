<!-- Square-nut assembly: table top at z = 0.82; square peg (3.2 cm) at (0.23, 0.10), round peg (r 2 cm) at
     (0.23, -0.10) as in robosuite's NutAssembly; one square nut with a handle. Hole inner half-width 0.02275 m
     leaves 6.75 mm clearance per side around the peg. -->
<mujoco model="skillchain_nut_square">
  <include file="common.xml"/>
  <include file="panda.xml"/>
  <include file="pegs.xml"/>
  <worldbody>
    <body name="nut" pos="-0.11 0.15 0.83">
      <freejoint name="nut_joint"/>
      <geom class="nut" name="nut_wall0" pos="-0.03325 0 0" size="0.0105 0.04375 0.01"/>
      <geom class="nut" name="nut_wall1" pos="0 0.03325 0" size="0.03125 0.0105 0.01"/>
      <geom class="nut" name="nut_wall2" pos="0 -0.03325 0" size="0.03125 0.0105 0.01"/>
      <geom class="nut" name="nut_wall3" pos="0.03325 0 0" size="0.0105 0.04375 0.01"/>
      <geom class="nut" name="nut_handle" pos="0.054 0 0" size="0.02525 0.015875 0.01"/>
      <site name="nut_handle" pos="0.054 0 0" size="0.005" group="2"/>
      <site name="nut_center" pos="0 0 0" size="0.005" group="2"/>
    </body>
  </worldbody>
</mujoco>
