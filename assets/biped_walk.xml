<!-- The SLIP-based musculoskeletal PAM biped of 000_a7f91e9dbb803bb7.txt (§3, Fig. 3A), planar.
     Every number comes from pam_envs/robots/biped.py (BipedParams), where each has its source;
     tests/test_biped_walk_model.py checks this file against it. Twelve PAMs as spatial tendons
     pam_<muscle>_<leg>, straight between two sites (000 eq. 9); the env adds their actuators. -->
<mujoco model="biped_walk">
  <compiler angle="degree" autolimits="true" inertiafromgeom="true"/>
  <option timestep="0.0005" integrator="implicitfast"/>
  <visual>
    <global offwidth="640" offheight="480"/>
  </visual>
  <default>
    <joint type="hinge" axis="0 1 0" damping="0.29" armature="0.002" limited="true" solreflimit="0.004 1"/>
    <geom contype="0" conaffinity="0" friction="1.0 0.005 0.0001"/>
    <default class="pad">
      <geom type="sphere" size="0.015" solref="0.03 1" contype="1" conaffinity="0" mass="0.005" rgba="0.15 0.15 0.15 1"/>
    </default>
  </default>
  <asset>
    <texture name="grid" type="2d" builtin="checker" rgb1="0.25 0.3 0.35" rgb2="0.4 0.45 0.5" width="512" height="512"/>
    <material name="grid" texture="grid" texrepeat="1 1" texuniform="true" reflectance="0.1"/>
    <texture name="sky" type="skybox" builtin="gradient" rgb1="0.6 0.7 0.8" rgb2="0.1 0.1 0.15" width="256" height="256"/>
  </asset>
  <worldbody>
    <light name="sun" pos="0 -2 4" dir="0 0.4 -1" directional="true" diffuse="0.8 0.8 0.8"/>
    <geom name="floor" type="plane" size="0 0 0.05" material="grid" contype="1" conaffinity="1"/>
    <body name="torso" pos="0 0 0.85094">
      <camera name="side" mode="trackcom" pos="0 -1.8 -0.35" xyaxes="1 0 0 0 0 1"/>
      <joint name="rootx" type="slide" axis="1 0 0" limited="false" damping="0" armature="0"/>
      <joint name="rootz" type="slide" axis="0 0 1" limited="false" damping="0" armature="0"/>
      <joint name="rooty" type="hinge" axis="0 1 0" limited="false" damping="0" armature="0"/>
      <geom name="body" type="box" size="0.09 0.11 0.07" pos="0 0 0.06" mass="10.0" contype="1" rgba="0.2 0.35 0.6 1"/>
      <site name="imu" pos="0 0 0" size="0.01"/>
      <site name="hip_back_left_a" pos="-0.06 0.07 0.04" size="0.008" rgba="0.9 0.6 0.1 1"/>
      <site name="hip_front_left_a" pos="0.04 0.07 0.04" size="0.008" rgba="0.9 0.6 0.1 1"/>
      <site name="hip_back_right_a" pos="-0.06 -0.07 0.04" size="0.008" rgba="0.9 0.6 0.1 1"/>
      <site name="hip_front_right_a" pos="0.04 -0.07 0.04" size="0.008" rgba="0.9 0.6 0.1 1"/>
      <body name="thigh_left" pos="0 0.07 0" euler="0 71.354 0">
        <joint name="hip_left" range="-10 10"/>
        <geom name="thigh_left" type="capsule" fromto="0 0 0 0.4 0 0" size="0.012" mass="0.45" rgba="0.55 0.6 0.7 1"/>
        <site name="hip_back_left_b" pos="0.2 0 -0.03" size="0.008" rgba="0.9 0.6 0.1 1"/>
        <site name="hip_front_left_b" pos="0.2 0 0.03" size="0.008" rgba="0.9 0.6 0.1 1"/>
        <site name="knee_flex_left_a" pos="0.306 0 -0.02" size="0.008" rgba="0.9 0.6 0.1 1"/>
        <site name="knee_ext_left_a" pos="0.104 0 0.014" size="0.008" rgba="0.9 0.6 0.1 1"/>
        <body name="shank_left" pos="0.4 0 0" euler="0 15.68 0">
          <joint name="knee_left" range="0 50"/>
          <geom name="shank_left" type="capsule" fromto="0 0 0 0.4 0 0" size="0.011" mass="0.35" rgba="0.55 0.6 0.7 1"/>
          <site name="knee_flex_left_b" pos="0.082 0 -0.022" size="0.008" rgba="0.9 0.6 0.1 1"/>
          <site name="knee_ext_left_b" pos="-0.037 0 0.035" size="0.008" rgba="0.9 0.6 0.1 1"/>
          <site name="ankle_ext_left_a" pos="0.144 0 0" size="0.008" rgba="0.9 0.6 0.1 1"/>
          <site name="ankle_flex_left_a" pos="0.313 0 0.006" size="0.008" rgba="0.9 0.6 0.1 1"/>
          <body name="foot_left" pos="0.4 0 0" euler="0 -90.68 0">
            <joint name="ankle_left" range="-15 30"/>
            <geom name="sole_left" type="capsule" fromto="-0.01464 0 -0.077755 0.16 0 0" size="0.006" mass="0.2" contype="0" conaffinity="0" rgba="0.55 0.6 0.7 1"/>
            <geom name="toe_left" class="pad" pos="0.16 0 0"/>
            <geom name="heel_left" class="pad" pos="-0.01464 0 -0.077755"/>
            <site name="toe_left" pos="0.16 0 0" size="0.004"/>
            <site name="switch_left" type="capsule" fromto="-0.01464 0 -0.077755 0.16 0 0" size="0.0195" rgba="0 0 0 0"/>
            <site name="ankle_ext_left_b" pos="-0.031 0 -0.006" size="0.008" rgba="0.9 0.6 0.1 1"/>
            <site name="ankle_flex_left_b" pos="0.016 0 0.025" size="0.008" rgba="0.9 0.6 0.1 1"/>
          </body>
        </body>
      </body>
      <body name="thigh_right" pos="0 -0.07 0" euler="0 71.354 0">
        <joint name="hip_right" range="-10 10"/>
        <geom name="thigh_right" type="capsule" fromto="0 0 0 0.4 0 0" size="0.012" mass="0.45" rgba="0.45 0.5 0.6 1"/>
        <site name="hip_back_right_b" pos="0.2 0 -0.03" size="0.008" rgba="0.9 0.6 0.1 1"/>
        <site name="hip_front_right_b" pos="0.2 0 0.03" size="0.008" rgba="0.9 0.6 0.1 1"/>
        <site name="knee_flex_right_a" pos="0.306 0 -0.02" size="0.008" rgba="0.9 0.6 0.1 1"/>
        <site name="knee_ext_right_a" pos="0.104 0 0.014" size="0.008" rgba="0.9 0.6 0.1 1"/>
        <body name="shank_right" pos="0.4 0 0" euler="0 15.68 0">
          <joint name="knee_right" range="0 50"/>
          <geom name="shank_right" type="capsule" fromto="0 0 0 0.4 0 0" size="0.011" mass="0.35" rgba="0.45 0.5 0.6 1"/>
          <site name="knee_flex_right_b" pos="0.082 0 -0.022" size="0.008" rgba="0.9 0.6 0.1 1"/>
          <site name="knee_ext_right_b" pos="-0.037 0 0.035" size="0.008" rgba="0.9 0.6 0.1 1"/>
          <site name="ankle_ext_right_a" pos="0.144 0 0" size="0.008" rgba="0.9 0.6 0.1 1"/>
          <site name="ankle_flex_right_a" pos="0.313 0 0.006" size="0.008" rgba="0.9 0.6 0.1 1"/>
          <body name="foot_right" pos="0.4 0 0" euler="0 -90.68 0">
            <joint name="ankle_right" range="-15 30"/>
            <geom name="sole_right" type="capsule" fromto="-0.01464 0 -0.077755 0.16 0 0" size="0.006" mass="0.2" contype="0" conaffinity="0" rgba="0.45 0.5 0.6 1"/>
            <geom name="toe_right" class="pad" pos="0.16 0 0"/>
            <geom name="heel_right" class="pad" pos="-0.01464 0 -0.077755"/>
            <site name="toe_right" pos="0.16 0 0" size="0.004"/>
            <site name="switch_right" type="capsule" fromto="-0.01464 0 -0.077755 0.16 0 0" size="0.0195" rgba="0 0 0 0"/>
            <site name="ankle_ext_right_b" pos="-0.031 0 -0.006" size="0.008" rgba="0.9 0.6 0.1 1"/>
            <site name="ankle_flex_right_b" pos="0.016 0 0.025" size="0.008" rgba="0.9 0.6 0.1 1"/>
          </body>
        </body>
      </body>
    </body>
  </worldbody>
  <tendon>
    <spatial name="pam_hip_back_left" width="0.009" rgba="0.85 0.3 0.2 1">
      <site site="hip_back_left_a"/>
      <site site="hip_back_left_b"/>
    </spatial>
    <spatial name="pam_hip_front_left" width="0.009" rgba="0.85 0.3 0.2 1">
      <site site="hip_front_left_a"/>
      <site site="hip_front_left_b"/>
    </spatial>
    <spatial name="pam_knee_flex_left" width="0.009" rgba="0.85 0.3 0.2 1">
      <site site="knee_flex_left_a"/>
      <site site="knee_flex_left_b"/>
    </spatial>
    <spatial name="pam_knee_ext_left" width="0.009" rgba="0.85 0.3 0.2 1">
      <site site="knee_ext_left_a"/>
      <site site="knee_ext_left_b"/>
    </spatial>
    <spatial name="pam_ankle_ext_left" width="0.009" rgba="0.85 0.3 0.2 1">
      <site site="ankle_ext_left_a"/>
      <site site="ankle_ext_left_b"/>
    </spatial>
    <spatial name="pam_ankle_flex_left" width="0.009" rgba="0.85 0.3 0.2 1">
      <site site="ankle_flex_left_a"/>
      <site site="ankle_flex_left_b"/>
    </spatial>
    <spatial name="pam_hip_back_right" width="0.009" rgba="0.85 0.3 0.2 1">
      <site site="hip_back_right_a"/>
      <site site="hip_back_right_b"/>
    </spatial>
    <spatial name="pam_hip_front_right" width="0.009" rgba="0.85 0.3 0.2 1">
      <site site="hip_front_right_a"/>
      <site site="hip_front_right_b"/>
    </spatial>
    <spatial name="pam_knee_flex_right" width="0.009" rgba="0.85 0.3 0.2 1">
      <site site="knee_flex_right_a"/>
      <site site="knee_flex_right_b"/>
    </spatial>
    <spatial name="pam_knee_ext_right" width="0.009" rgba="0.85 0.3 0.2 1">
      <site site="knee_ext_right_a"/>
      <site site="knee_ext_right_b"/>
    </spatial>
    <spatial name="pam_ankle_ext_right" width="0.009" rgba="0.85 0.3 0.2 1">
      <site site="ankle_ext_right_a"/>
      <site site="ankle_ext_right_b"/>
    </spatial>
    <spatial name="pam_ankle_flex_right" width="0.009" rgba="0.85 0.3 0.2 1">
      <site site="ankle_flex_right_a"/>
      <site site="ankle_flex_right_b"/>
    </spatial>
  </tendon>
  <equality>
    <!-- the experimenter's hands (000 §5.1): hold the body's x, pitch and height, the right (back)
         foot pressed on the ground (BipedParams.hold_press), the left one in the air -->
    <joint name="hold_x" joint1="rootx" active="false" solref="0.004 1"/>
    <joint name="hold_pitch" joint1="rooty" active="false" solref="0.004 1"/>
    <joint name="hold_z" joint1="rootz" active="false" solref="0.004 1"/>
  </equality>
  <sensor>
    <touch name="switch_left" site="switch_left"/>
    <touch name="switch_right" site="switch_right"/>
  </sensor>
</mujoco>
