<!--
  V2A-Sim Panda-style arm: the project's own MJCF, written from the public Franka
  Emika Panda kinematics (Craig-convention DH: d1 0.333, d3 0.316, a4 0.0825,
  a5 -0.0825, d5 0.384, a7 0.088, flange 0.107) and joint limits. Simple capsule
  and box geoms; nothing downloaded. Additions for V2A: a force-limited parallel
  gripper (two position actuators with force limits), a retractable suction cup
  (slide joint; the vacuum pull is applied by v2a_sim/sim/suction.py as equal
  and opposite forces while the cup touches an object) for grasp::attach, a wrist force-torque
  sensor at the hand, and named sites (tcp, ft_site, suction_site).

  The scene builder (v2a_sim/sim/scene.py) loads this file, adds the table,
  objects and cameras, and re-creates the `home` keyframe for the full model.
-->
<mujoco model="v2a_panda">
  <compiler angle="radian" autolimits="true"/>
  <option timestep="0.002" integrator="implicitfast" cone="elliptic" impratio="10"/>

  <default>
    <default class="visual">
      <geom contype="0" conaffinity="0" group="2" density="0"/>
    </default>
    <default class="collision">
      <geom contype="1" conaffinity="1" group="3" condim="4" density="0"/>
      <default class="arm_collision">
        <geom contype="2" conaffinity="1" friction="0.6 0.01 0.0001"/>
      </default>
      <default class="finger_pad">
        <geom contype="2" conaffinity="1" condim="4" friction="1.0 0.02 0.0001"
              solref="0.004 1" solimp="0.95 0.99 0.001"/>
      </default>
    </default>
    <default class="panda">
      <joint axis="0 0 1" armature="0.1" damping="1" range="-2.8973 2.8973"/>
      <position ctrlrange="-2.8973 2.8973" forcerange="-87 87"/>
      <default class="panda_wrist">
        <position forcerange="-12 12"/>
      </default>
      <default class="finger">
        <joint type="slide" axis="0 1 0" range="0 0.04" armature="0.1" damping="5"/>
        <position ctrlrange="0 0.04" forcerange="-70 70" kp="2000" kv="40"/>
      </default>
    </default>
  </default>

  <asset>
    <material name="panda_white" rgba="0.92 0.92 0.92 1" specular="0.3"/>
    <material name="panda_dark" rgba="0.15 0.15 0.17 1" specular="0.2"/>
    <material name="panda_pad" rgba="0.08 0.08 0.08 1"/>
    <material name="suction_blue" rgba="0.15 0.35 0.8 1"/>
  </asset>

  <worldbody>
    <body name="link0" childclass="panda">
      <inertial mass="0.63" pos="-0.041 0 0.05" diaginertia="0.0032 0.0032 0.0032"/>
      <geom name="link0_visual" class="visual" type="cylinder" size="0.09 0.07" pos="0 0 0.07" material="panda_white"/>
      <geom name="link0_collision" class="arm_collision" type="cylinder" size="0.09 0.07" pos="0 0 0.07"/>
      <body name="link1" pos="0 0 0.333" gravcomp="1">
        <inertial mass="4.97" pos="0.0039 0.0021 -0.0476" diaginertia="0.0703 0.0707 0.0091"/>
        <joint name="joint1"/>
        <geom name="link1_visual" class="visual" type="capsule" fromto="0 0 -0.19 0 0 -0.02" size="0.06" material="panda_white"/>
        <geom name="link1_collision" class="arm_collision" type="capsule" fromto="0 0 -0.19 0 0 -0.02" size="0.06"/>
        <body name="link2" quat="1 -1 0 0" gravcomp="1">
          <inertial mass="0.647" pos="-0.0031 -0.0287 0.0035" diaginertia="0.0080 0.0280 0.0260"/>
          <joint name="joint2" range="-1.7628 1.7628"/>
          <geom name="link2_visual" class="visual" type="capsule" fromto="0 0 -0.04 0 -0.19 0" size="0.06" material="panda_white"/>
          <geom name="link2_collision" class="arm_collision" type="capsule" fromto="0 0 -0.04 0 -0.19 0" size="0.06"/>
          <body name="link3" pos="0 -0.316 0" quat="1 1 0 0" gravcomp="1">
            <inertial mass="3.229" pos="0.0275 0.0393 -0.0665" diaginertia="0.0372 0.0369 0.0108"/>
            <joint name="joint3"/>
            <geom name="link3_visual" class="visual" type="capsule" fromto="0 0 -0.14 0 0 -0.02" size="0.055" material="panda_white"/>
            <geom name="link3_elbow_visual" class="visual" type="capsule" fromto="0 0 0 0.0825 0 0" size="0.055" material="panda_dark"/>
            <geom name="link3_collision" class="arm_collision" type="capsule" fromto="0 0 -0.14 0.0825 0 0" size="0.055"/>
            <body name="link4" pos="0.0825 0 0" quat="1 1 0 0" gravcomp="1">
              <inertial mass="3.588" pos="-0.0532 0.1044 0.0274" diaginertia="0.0259 0.0196 0.0283"/>
              <joint name="joint4" range="-3.0718 -0.0698"/>
              <geom name="link4_visual" class="visual" type="capsule" fromto="0 0 0 -0.0825 0.09 0" size="0.055" material="panda_white"/>
              <geom name="link4_collision" class="arm_collision" type="capsule" fromto="0 0 0 -0.0825 0.09 0" size="0.055"/>
              <body name="link5" pos="-0.0825 0.384 0" quat="1 -1 0 0" gravcomp="1">
                <inertial mass="1.226" pos="-0.0120 0.0410 -0.0387" diaginertia="0.0355 0.0294 0.0087"/>
                <joint name="joint5"/>
                <geom name="link5_visual" class="visual" type="capsule" fromto="0 0 -0.27 0 0 -0.03" size="0.05" material="panda_white"/>
                <geom name="link5_collision" class="arm_collision" type="capsule" fromto="0 0 -0.27 0 0 -0.03" size="0.05"/>
                <body name="link6" quat="1 1 0 0" gravcomp="1">
                  <inertial mass="1.666" pos="0.0601 -0.0141 -0.0105" diaginertia="0.0020 0.0040 0.0054"/>
                  <joint name="joint6" range="-0.0175 3.7525"/>
                  <geom name="link6_visual" class="visual" type="capsule" fromto="0 0 -0.02 0.088 0 -0.02" size="0.045" material="panda_white"/>
                  <geom name="link6_collision" class="arm_collision" type="capsule" fromto="0 0 -0.02 0.088 0 -0.02" size="0.045"/>
                  <body name="link7" pos="0.088 0 0" quat="1 1 0 0" gravcomp="1">
                    <inertial mass="0.735" pos="0.0105 0.0105 0.0795" diaginertia="0.0126 0.0101 0.0049"/>
                    <joint name="joint7"/>
                    <geom name="link7_visual" class="visual" type="cylinder" fromto="0 0 0.0 0 0 0.1" size="0.04" material="panda_dark"/>
                    <geom name="link7_collision" class="arm_collision" type="cylinder" fromto="0 0 0.0 0 0 0.1" size="0.04"/>
                    <body name="hand" pos="0 0 0.107" quat="0.9238795 0 0 -0.3826834" gravcomp="1">
                      <inertial mass="0.73" pos="-0.01 0 0.03" diaginertia="0.001 0.0025 0.0017"/>
                      <site name="ft_site" pos="0 0 0" size="0.01" rgba="1 0 0 0.3" group="4"/>
                      <site name="tcp" pos="0 0 0.1034" size="0.006" rgba="0 1 0 0.5" group="4"/>
                      <geom name="hand_visual" class="visual" type="box" size="0.025 0.1 0.029" pos="0 0 0.029" material="panda_white"/>
                      <geom name="hand_collision" class="arm_collision" type="box" size="0.025 0.1 0.029" pos="0 0 0.029"/>
                      <camera name="wrist_cam" pos="0.05 0 0.03" xyaxes="0 -1 0 0.97 0 0.26" fovy="70"/>
                      <body name="left_finger" pos="0 0 0.0584" gravcomp="1">
                        <inertial mass="0.015" pos="0 0.0085 0.027" diaginertia="2.4e-6 2.4e-6 1.1e-6"/>
                        <joint name="finger_joint1" class="finger"/>
                        <geom name="left_finger_visual" class="visual" type="box" size="0.01 0.0085 0.027" pos="0 0.0085 0.027" material="panda_dark"/>
                        <geom name="left_finger_collision" class="arm_collision" type="box" size="0.01 0.0085 0.017" pos="0 0.0085 0.017"/>
                        <geom name="left_pad" class="finger_pad" type="box" size="0.01 0.0085 0.01" pos="0 0.0085 0.044"/>
                        <geom name="left_pad_visual" class="visual" type="box" size="0.0101 0.002 0.01" pos="0 0.0012 0.044" material="panda_pad"/>
                      </body>
                      <body name="right_finger" pos="0 0 0.0584" quat="0 0 0 1" gravcomp="1">
                        <inertial mass="0.015" pos="0 0.0085 0.027" diaginertia="2.4e-6 2.4e-6 1.1e-6"/>
                        <joint name="finger_joint2" class="finger"/>
                        <geom name="right_finger_visual" class="visual" type="box" size="0.01 0.0085 0.027" pos="0 0.0085 0.027" material="panda_dark"/>
                        <geom name="right_finger_collision" class="arm_collision" type="box" size="0.01 0.0085 0.017" pos="0 0.0085 0.017"/>
                        <geom name="right_pad" class="finger_pad" type="box" size="0.01 0.0085 0.01" pos="0 0.0085 0.044"/>
                        <geom name="right_pad_visual" class="visual" type="box" size="0.0101 0.002 0.01" pos="0 0.0012 0.044" material="panda_pad"/>
                      </body>
                      <body name="suction_cup" pos="0 0 0.046" gravcomp="1">
                        <inertial mass="0.02" pos="0 0 0" diaginertia="2e-6 2e-6 2e-6"/>
                        <joint name="suction_slide" type="slide" axis="0 0 1" range="0 0.06" damping="2" armature="0.01"/>
                        <geom name="suction_rod_visual" class="visual" type="cylinder" size="0.004 0.02" pos="0 0 -0.01" material="panda_dark"/>
                        <geom name="suction_cup_visual" class="visual" type="cylinder" size="0.012 0.003" pos="0 0 0.009" material="suction_blue"/>
                        <geom name="suction_cup_collision" class="arm_collision" type="cylinder" size="0.012 0.003" pos="0 0 0.009" margin="0.004" gap="0.004" priority="2" condim="6" friction="1.0 0.02 0.006" solref="0.004 1" solimp="0.95 0.99 0.001"/>
                        <site name="suction_site" pos="0 0 0.012" size="0.005" rgba="0 0 1 0.5" group="4"/>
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
    <position name="actuator1" class="panda" joint="joint1" kp="4500" kv="450"/>
    <position name="actuator2" class="panda" joint="joint2" kp="4500" kv="450" ctrlrange="-1.7628 1.7628"/>
    <position name="actuator3" class="panda" joint="joint3" kp="3500" kv="350"/>
    <position name="actuator4" class="panda" joint="joint4" kp="3500" kv="350" ctrlrange="-3.0718 -0.0698"/>
    <position name="actuator5" class="panda_wrist" joint="joint5" kp="2000" kv="200"/>
    <position name="actuator6" class="panda_wrist" joint="joint6" kp="2000" kv="200" ctrlrange="-0.0175 3.7525"/>
    <position name="actuator7" class="panda_wrist" joint="joint7" kp="2000" kv="200"/>
    <position name="finger_left" class="finger" joint="finger_joint1"/>
    <position name="finger_right" class="finger" joint="finger_joint2"/>
    <position name="suction_extend" joint="suction_slide" kp="300" kv="10" ctrlrange="0 0.06" forcerange="-20 20"/>
  </actuator>

  <sensor>
    <force name="wrist_force" site="ft_site"/>
    <torque name="wrist_torque" site="ft_site"/>
    <framepos name="tcp_pos" objtype="site" objname="tcp"/>
    <framequat name="tcp_quat" objtype="site" objname="tcp"/>
    <jointpos name="finger_left_pos" joint="finger_joint1"/>
    <jointpos name="finger_right_pos" joint="finger_joint2"/>
    <actuatorfrc name="finger_left_force" actuator="finger_left"/>
    <actuatorfrc name="finger_right_force" actuator="finger_right"/>
  </sensor>

  <keyframe>
    <key name="home" qpos="0 0 0 -1.5708 0 1.5708 -0.7854 0.04 0.04 0"
         ctrl="0 0 0 -1.5708 0 1.5708 -0.7854 0.04 0.04 0"/>
  </keyframe>
</mujoco>
