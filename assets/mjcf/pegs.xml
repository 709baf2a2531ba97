<!-- Nut-assembly table and pegs (positions from robosuite's NutAssembly: pegs are absolute, 0.2 m tall,
     centred at z = 0.85, top at 0.95). Nut collision defaults live here too. -->
<mujoco>
  <default>
    <default class="nut">
      <geom type="box" contype="2" conaffinity="3" condim="4" density="300" friction="0.95 0.02 0.0001"
            rgba="0.8 0.6 0.2 1"/>
    </default>
  </default>
  <worldbody>
    <geom name="table" class="world" type="box" pos="0 0 0.795" size="0.4 0.4 0.025" material="table"/>
    <body name="peg_square" pos="0.23 0.10 0.85">
      <geom name="peg_square_geom" class="world" type="box" size="0.016 0.016 0.1" rgba="0.5 0.5 0.55 1"/>
    </body>
    <body name="peg_round" pos="0.23 -0.10 0.85">
      <geom name="peg_round_geom" class="world" type="cylinder" size="0.02 0.1" rgba="0.5 0.5 0.55 1"/>
    </body>
  </worldbody>
</mujoco>
