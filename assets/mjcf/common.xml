<!-- Settings and world parts shared by every skillchain scene (included by the task scenes). -->
<mujoco>
  <compiler angle="radian" autolimits="true"/>
  <!-- 2 ms physics step (20 Hz control = 25 substeps, set in the env config). implicitfast integrates joint
       damping implicitly; elliptic cones with impratio 10 give slip-free grasps of light objects; 50 line-search
       iterations (robosuite's) keep box-box contacts from injecting energy (10 threw dropped cubes). -->
  <option timestep="0.002" integrator="implicitfast" cone="elliptic" impratio="10" iterations="30"
          ls_iterations="50" tolerance="1e-8"/>
  <size memory="4M"/>
  <visual>
    <global offwidth="640" offheight="480"/>
    <quality shadowsize="1024"/>
  </visual>
  <default>
    <default class="world">
      <geom contype="2" conaffinity="3" condim="3" friction="1 0.005 0.0001"/>
    </default>
  </default>
  <asset>
    <texture name="grid" type="2d" builtin="checker" rgb1="0.82 0.84 0.86" rgb2="0.72 0.74 0.76" width="256" height="256"/>
    <texture name="sky" type="skybox" builtin="gradient" rgb1="0.75 0.82 0.9" rgb2="0.35 0.4 0.48" width="128" height="128"/>
    <material name="floor" texture="grid" texrepeat="6 6"/>
    <material name="table" rgba="0.55 0.42 0.3 1"/>
  </asset>
  <worldbody>
    <light name="key" pos="0.2 -0.8 2.5" dir="-0.1 0.3 -1" directional="true" diffuse="0.7 0.7 0.7"/>
    <light name="fill" pos="-1 1 2" dir="0.4 -0.4 -1" directional="true" diffuse="0.3 0.3 0.3"/>
    <geom name="floor" class="world" type="plane" size="3 3 0.1" material="floor"/>
    <camera name="front" pos="0.95 0.7 1.6" xyaxes="-0.581 0.814 0 -0.327 -0.233 0.916" fovy="42"/>
  </worldbody>
</mujoco>
