<!--
  Franka Emika Panda arm + Panda hand, written for skillchain from published facts.

  Sources (facts only; no XML copied from other projects):
  - Kinematics: Franka Emika "Robot and interface specifications" (modified DH):
      a = [0, 0, 0, 0.0825, -0.0825, 0, 0.088], d = [0.333, 0, 0.316, 0, 0.384, 0, 0], flange d = 0.107,
      alpha = [0, -pi/2, pi/2, pi/2, -pi/2, pi/2, pi/2]. Body frames below are those DH frames.
  - Joint limits (rad): q1,q3,q5,q7 +-2.8973; q2 +-1.7628; q4 -3.0718..-0.0698; q6 -0.0175..3.7525 (datasheet).
  - Torque limits: 87 N.m (joints 1-4), 12 N.m (joints 5-7) (datasheet) -> actuator ctrlrange.
  - Link masses: Gaz et al., "Dynamic identification of the Franka Emika Panda robot", IEEE RA-L 4(4), 2019
    (4.9707, 0.6469, 3.2286, 3.5879, 1.2259, 1.6666, 0.7355 kg); centres of mass and principal inertias are
    diagonal approximations of the same identification.
  - Hand: Franka Hand datasheet: 0.73 kg, stroke 2 x 40 mm (max width 80 mm), continuous grip force 70 N;
    flange-to-hand rotation -45 deg about z; finger base 0.0584 m and TCP 0.1034 m from the flange.
  Collision shapes are primitive capsules/boxes sized to the links' published envelope; arm self-collision is
  off (contype 1 / conaffinity 2: the robot collides with the world and objects, not with itself).
  Joint damping/armature are skillchain choices documented in docs/simulation.md.
-->
<mujoco model="panda">
  <default>
    <default class="panda">
      <joint type="hinge" axis="0 0 1" limited="true" armature="0.1" frictionloss="0.1"/>
      <geom contype="1" conaffinity="2" condim="3" group="1" rgba="0.95 0.95 0.95 1" density="0"/>
      <default class="panda_visual">
        <geom contype="0" conaffinity="0" group="1" density="0"/>
      </default>
      <default class="finger">
        <joint type="slide" axis="0 1 0" range="0 0.04" damping="100" armature="1" frictionloss="1"/>
        <geom contype="1" conaffinity="2" condim="4" friction="1.5 0.005 0.0001" solref="0.01 1"
              solimp="0.9 0.95 0.001" rgba="0.2 0.2 0.2 1" group="1"/>
      </default>
    </default>
  </default>

  <worldbody>
    <body name="panda_base" pos="-0.56 0 0.912" childclass="panda">
      <geom name="pedestal" type="cylinder" size="0.15 0.456" pos="0 0 -0.456" rgba="0.3 0.3 0.3 1"/>
      <body name="link0">
        <inertial pos="-0.041 0 0.05" mass="0.63" diaginertia="0.003 0.003 0.003"/>
        <geom name="link0_c" type="capsule" fromto="-0.04 0 0.03 -0.04 0 0.12" size="0.09"/>
        <body name="link1" pos="0 0 0.333">
          <inertial pos="0.0039 0.0021 -0.0476" mass="4.9707" diaginertia="0.7034 0.7066 0.0091"/>
          <joint name="joint1" range="-2.8973 2.8973" damping="10"/>
          <geom name="link1_c" type="capsule" fromto="0 0 -0.19 0 0 -0.03" size="0.06"/>
          <body name="link2" quat="0.7071068 -0.7071068 0 0">
            <inertial pos="-0.0031 -0.0287 0.0035" mass="0.6469" diaginertia="0.0080 0.0281 0.0260"/>
            <joint name="joint2" range="-1.7628 1.7628" damping="10"/>
            <geom name="link2_c" type="capsule" fromto="0 0 0 0 -0.19 0" size="0.06"/>
            <body name="link3" pos="0 -0.316 0" quat="0.7071068 0.7071068 0 0">
              <inertial pos="0.0275 0.0393 -0.0665" mass="3.2286" diaginertia="0.0372 0.0362 0.0108"/>
              <joint name="joint3" range="-2.8973 2.8973" damping="8"/>
              <geom name="link3_c" type="capsule" fromto="0 0 -0.12 0 0 -0.03" size="0.06"/>
              <geom name="link3_elbow" type="capsule" fromto="0.0825 0 -0.04 0.0825 0 0.04" size="0.055"/>
              <body name="link4" pos="0.0825 0 0" quat="0.7071068 0.7071068 0 0">
                <inertial pos="-0.0532 0.1044 0.0275" mass="3.5879" diaginertia="0.0259 0.0196 0.0283"/>
                <joint name="joint4" range="-3.0718 -0.0698" damping="8"/>
                <geom name="link4_c" type="capsule" fromto="-0.0825 0.05 0 -0.0825 0.12 0" size="0.055"/>
                <body name="link5" pos="-0.0825 0.384 0" quat="0.7071068 -0.7071068 0 0">
                  <inertial pos="-0.0120 0.0411 -0.0384" mass="1.2259" diaginertia="0.0355 0.0295 0.0086"/>
                  <joint name="joint5" range="-2.8973 2.8973" damping="2"/>
                  <geom name="link5_c" type="capsule" fromto="0 0 -0.24 0 0 -0.1" size="0.05"/>
                  <geom name="link5_wrist" type="capsule" fromto="0 0.08 -0.1 0 0.08 -0.02" size="0.04"/>
                  <body name="link6" quat="0.7071068 0.7071068 0 0">
                    <inertial pos="0.0601 -0.0141 -0.0105" mass="1.6666" diaginertia="0.0020 0.0044 0.0054"/>
                    <joint name="joint6" range="-0.0175 3.7525" damping="2"/>
                    <geom name="link6_c" type="capsule" fromto="0 0 -0.03 0.088 0 -0.03" size="0.045"/>
                    <body name="link7" pos="0.088 0 0" quat="0.7071068 0.7071068 0 0">
                      <inertial pos="0.0105 -0.0043 0.0616" mass="0.7355" diaginertia="0.0125 0.0100 0.0048"/>
                      <joint name="joint7" range="-2.8973 2.8973" damping="1"/>
                      <geom name="link7_c" type="cylinder" pos="0 0 0.08" size="0.045 0.027"/>
                      <body name="hand" pos="0 0 0.107" quat="0.9238795 0 0 -0.3826834">
                        <inertial pos="-0.01 0 0.03" mass="0.73" diaginertia="0.001 0.0025 0.0017"/>
                        <geom name="hand_c" type="box" pos="0 0 0.03" size="0.025 0.1 0.03" rgba="0.9 0.9 0.9 1"/>
                        <site name="grip_site" pos="0 0 0.1034" size="0.006" rgba="1 0.2 0.2 1" group="2"/>
                        <body name="left_finger" pos="0 0 0.0584">
                          <inertial pos="0 0.01 0.027" mass="0.015" diaginertia="2.4e-6 2.4e-6 1e-6"/>
                          <joint name="finger_left" class="finger" axis="0 1 0"/>
                          <geom name="left_finger_c" class="finger" type="box" pos="0 0.012 0.025" size="0.01 0.004 0.025"/>
                          <geom name="left_pad" class="finger" type="box" pos="0 0.004 0.045" size="0.009 0.004 0.01" rgba="0.1 0.1 0.1 1"/>
                        </body>
                        <body name="right_finger" pos="0 0 0.0584">
                          <inertial pos="0 -0.01 0.027" mass="0.015" diaginertia="2.4e-6 2.4e-6 1e-6"/>
                          <joint name="finger_right" class="finger" axis="0 -1 0"/>
                          <geom name="right_finger_c" class="finger" type="box" pos="0 -0.012 0.025" size="0.01 0.004 0.025"/>
                          <geom name="right_pad" class="finger" type="box" pos="0 -0.004 0.045" size="0.009 0.004 0.01" rgba="0.1 0.1 0.1 1"/>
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
    <!-- Joint torque motors; ctrlrange = the datasheet torque limits. The env writes scale*a + qfrc_bias. -->
    <motor name="torque1" joint="joint1" ctrlrange="-87 87"/>
    <motor name="torque2" joint="joint2" ctrlrange="-87 87"/>
    <motor name="torque3" joint="joint3" ctrlrange="-87 87"/>
    <motor name="torque4" joint="joint4" ctrlrange="-87 87"/>
    <motor name="torque5" joint="joint5" ctrlrange="-12 12"/>
    <motor name="torque6" joint="joint6" ctrlrange="-12 12"/>
    <motor name="torque7" joint="joint7" ctrlrange="-12 12"/>
    <!-- Finger position servos: kp 1000 N/m capped at 20 N per finger (robosuite's Panda-gripper values; the
         stiffer 2000 N/m / 35 N launched light cubes, see docs/simulation.md). -->
    <position name="finger_left_servo" joint="finger_left" kp="1000" ctrlrange="0 0.04" forcerange="-20 20"/>
    <position name="finger_right_servo" joint="finger_right" kp="1000" ctrlrange="0 0.04" forcerange="-20 20"/>
  </actuator>
</mujoco>
