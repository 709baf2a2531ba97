<!-- Door opening: a latched pull door (a gate-like door on posts standing on the floor) beside the robot.
     Layout (door_root frame, nominal pose = world-aligned): the panel (0.44 x 0.04 x 0.40 m) lies in the
     x-z plane, hinge on its -x edge, handle lever on its +y face (the side facing the robot), so the door
     swings toward +y (a pull door). The lever sits 3 cm below the panel's top edge: the Panda hand is 20 cm
     across its finger axis, so a top-down grasp of a lever 7.5 cm in front of a tall panel would put the
     hand into the panel; with the lever near the top edge the hand passes over it. The latch is a real mechanism: a bolt on the handle's shaft reaches past
     the panel edge behind a strike plate on the frame; the door can only open once the handle has turned the
     bolt clear of the strike (about 1.15 rad, below the paper's turn target 5*pi/12 = 1.309 rad).
     Hinge range 0..pi/2 so the paper's pull target pi/6 is reachable (robosuite's 0..0.4 rad range is not). -->
<mujoco model="skillchain_door">
  <include file="common.xml"/>
  <include file="panda.xml"/>
  <worldbody>
    <!-- mocap: the whole door assembly is placed per episode through data.mocap_pos/quat -->
    <body name="door_root" mocap="true" pos="-0.19 -0.37 0.905">
      <geom name="hinge_post" class="world" type="cylinder" pos="-0.28 0 -0.35" size="0.02 0.555" rgba="0.45 0.3 0.2 1"/>
      <geom name="latch_post" class="world" type="box" pos="0.259 -0.02 -0.35" size="0.031 0.0115 0.555" rgba="0.45 0.3 0.2 1"/>
      <geom name="strike" class="world" type="box" pos="0.259 0.0235 0.075" size="0.031 0.0115 0.275" rgba="0.45 0.3 0.2 1"/>
      <body name="door" pos="-0.255 0 0">
        <joint name="hinge" type="hinge" axis="0 0 1" range="0 1.5708" damping="1" frictionloss="0.2" armature="0.01"/>
        <geom name="panel" class="world" type="box" pos="0.255 0 0" size="0.22 0.02 0.2" density="500" rgba="0.8 0.65 0.45 1"/>
        <site name="door_center" pos="0.255 0 0" size="0.005" group="2"/>
        <body name="latch" pos="0.43 0 0.17">
          <inertial pos="-0.03 0.07 0" mass="0.2" diaginertia="0.0006 0.0002 0.0006"/>
          <!-- positive angle turns the lever end down; the spring (0.5 N.m/rad, damping 0.2) returns it to 0 -->
          <joint name="latch" type="hinge" axis="0 -1 0" range="0 1.5708" stiffness="0.5" springref="0"
                 damping="0.2" frictionloss="0.05" armature="0.001"/>
          <geom name="handle_base" class="world" type="cylinder" fromto="0 0.02 0 0 0.15 0" size="0.016" rgba="0.75 0.75 0.78 1"/>
          <geom name="lever" class="world" type="box" pos="-0.065 0.135 0" size="0.065 0.012 0.016" rgba="0.75 0.75 0.78 1" condim="4"/>
          <geom name="bolt" class="world" type="box" pos="0.07 0 0" size="0.04 0.008 0.008" rgba="0.6 0.6 0.6 1"/>
          <site name="handle" pos="-0.1 0.135 0" size="0.006" rgba="0.2 0.2 1 1" group="2"/>
        </body>
      </body>
    </body>
  </worldbody>
</mujoco>
