<!-- Block stacking: table top at z = 0.80 (0.8 x 0.8 m), a red 4 cm cube A (the one picked) and a green 5 cm
     cube B (the base). Sizes, masses (density 1000) and placement ranges follow robosuite's Stack. -->
<mujoco model="skillchain_stack">
  <include file="common.xml"/>
  <include file="panda.xml"/>
  <worldbody>
    <geom name="table" class="world" type="box" pos="0 0 0.775" size="0.4 0.4 0.025" material="table"/>
    <body name="cube_a" pos="0 0 0.82">
      <freejoint name="cube_a_joint"/>
      <geom name="cube_a_geom" class="world" type="box" size="0.02 0.02 0.02" density="1000" solref="0.02 1" rgba="0.85 0.15 0.15 1"/>
    </body>
    <body name="cube_b" pos="0.1 0.1 0.825">
      <freejoint name="cube_b_joint"/>
      <geom name="cube_b_geom" class="world" type="box" size="0.025 0.025 0.025" density="1000" solref="0.02 1" rgba="0.15 0.7 0.2 1"/>
    </body>
  </worldbody>
</mujoco>
