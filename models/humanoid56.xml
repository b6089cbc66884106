<!--
  humanoid56: 56 kg, 1.50 m humanoid for push-recovery experiments (MuJoCo 2.2.2).

  Conventions
    * Robot faces +x, left is +y, z is up. All body frames are aligned with the world in
      the zero pose (no body quats), so every joint axis / ball-joint dof is expressed in a
      world-aligned frame. Each body's origin is at its parent joint.
    * Pitch: a positive rotation about +y swings a downward-pointing limb backward (-x).
      Hence hip flexion is a negative y rotation, knee flexion is positive (axis 0 1 0),
      elbow/wrist flexion is positive about 0 -1 0 (forearm swings forward).
    * Masses are set per geom (sum 56.000 kg); inertias are computed from the geoms.
    * Collision groups (contype / conaffinity):
        floor       1 / 1
        legs        2 / 3   (thighs, shanks, soles: collide with floor and with each other)
        upper body  4 / 1   (pelvis, trunk, head, arms: collide with the floor only;
                             objects with contype 1 will also hit them)
      Parent/child bodies never collide (MuJoCo's parent filter).
    * Actuators: one motor per dof, in dof order (actuator i drives qvel[6+i]);
      ball joints get three motors with unit gear on their local x/y/z dofs.
      gear = 1 everywhere, so ctrl is the joint torque in N m.
  Leg segment lengths: thigh 0.3657 m, shank 0.378 m (chosen so that the joint heights
  in keyframe "stand" are ankle 0.0585, knee 0.43, hip 0.795 m).
-->
<mujoco model="humanoid56">
  <compiler angle="radian" inertiafromgeom="true"/>
  <option timestep="0.001" integrator="Euler"/>
  <size/>

  <visual>
    <global offwidth="1280" offheight="720"/>
    <quality shadowsize="4096"/>
    <headlight ambient="0.3 0.3 0.3" diffuse="0.5 0.5 0.5" specular="0.1 0.1 0.1"/>
    <map znear="0.01"/>
  </visual>

  <asset>
    <texture name="skybox" type="skybox" builtin="gradient" rgb1="0.4 0.6 0.8" rgb2="0 0 0"
             width="512" height="512"/>
    <texture name="checker" type="2d" builtin="checker" rgb1="0.2 0.3 0.4" rgb2="0.3 0.4 0.5"
             width="512" height="512" mark="edge" markrgb="0.8 0.8 0.8"/>
    <material name="floor" texture="checker" texrepeat="10 10" texuniform="true" reflectance="0.2"/>
    <material name="body" rgba="0.75 0.6 0.5 1"/>
    <material name="trunk" rgba="0.3 0.45 0.7 1"/>
    <material name="leg" rgba="0.35 0.35 0.4 1"/>
    <material name="sole" rgba="0.15 0.15 0.15 1"/>
  </asset>

  <default>
    <motor ctrllimited="true"/>
    <!-- all non-root joints -->
    <default class="joint">
      <joint limited="true" damping="0.5" armature="0.02"/>
      <default class="leg_joint">
        <joint armature="0.05"/>
      </default>
      <default class="light_joint">
        <joint damping="0.2"/>
      </default>
    </default>
    <default class="leg">
      <geom contype="2" conaffinity="3" condim="3" material="leg"/>
      <default class="sole">
        <geom type="box" friction="1.0 0.005 0.0001" material="sole"/>
      </default>
    </default>
    <default class="upper">
      <geom contype="4" conaffinity="1" condim="3" material="body"/>
    </default>
  </default>

  <worldbody>
    <light name="sun" directional="true" pos="0 0 5" dir="-0.3 0.2 -1" diffuse="0.7 0.7 0.7"
           specular="0.2 0.2 0.2" castshadow="true"/>
    <geom name="floor" type="plane" size="20 20 0.05" material="floor"
          contype="1" conaffinity="1" condim="3"/>

    <body name="pelvis" pos="0 0 0.9">
      <freejoint name="root"/>
      <camera name="track" mode="trackcom" pos="0 -3 0.3" xyaxes="1 0 0 0 0.1 1"/>
      <geom name="pelvis" class="upper" type="box" size="0.085 0.13 0.065" mass="7.84"
            material="trunk"/>

      <body name="abdomen" pos="0 0 0.065">
        <joint name="waist" class="joint" type="ball" range="0 0.611"/>
        <geom name="abdomen" class="upper" type="box" pos="0 0 0.075" size="0.075 0.12 0.075"
              mass="7.84" material="trunk"/>

        <body name="chest" pos="0 0 0.15">
          <joint name="chest" class="joint" type="ball" range="0 0.611"/>
          <geom name="chest" class="upper" type="box" pos="0 0 0.11" size="0.085 0.14 0.11"
                mass="12.208" material="trunk"/>

          <body name="head" pos="0 0 0.22">
            <joint name="neck" class="light_joint" type="ball" range="0 0.785"/>
            <geom name="neck" class="upper" type="capsule" fromto="0 0 0 0 0 0.04" size="0.04"
                  mass="0.48"/>
            <geom name="head" class="upper" type="sphere" pos="0 0 0.115" size="0.095" mass="4.0"/>
          </body>

          <body name="upper_arm_left" pos="0 0.18 0.157">
            <joint name="shoulder_left" class="joint" type="ball" range="0 2.618"/>
            <geom name="upper_arm_left" class="upper" type="capsule" fromto="0 0 -0.02 0 0 -0.26"
                  size="0.04" mass="1.568"/>
            <body name="forearm_left" pos="0 0 -0.28">
              <joint name="elbow_left" class="joint" type="hinge" axis="0 -1 0" range="0 2.618"/>
              <geom name="forearm_left" class="upper" type="capsule" fromto="0 0 -0.02 0 0 -0.2"
                    size="0.033" mass="0.896"/>
              <body name="hand_left" pos="0 0 -0.22">
                <joint name="wrist_left" class="light_joint" type="hinge" axis="0 -1 0"
                       range="-1.047 1.047"/>
                <geom name="hand_left" class="upper" type="capsule" fromto="0 0 -0.02 0 0 -0.13"
                      size="0.03" mass="0.336"/>
              </body>
            </body>
          </body>

          <body name="upper_arm_right" pos="0 -0.18 0.157">
            <joint name="shoulder_right" class="joint" type="ball" range="0 2.618"/>
            <geom name="upper_arm_right" class="upper" type="capsule" fromto="0 0 -0.02 0 0 -0.26"
                  size="0.04" mass="1.568"/>
            <body name="forearm_right" pos="0 0 -0.28">
              <joint name="elbow_right" class="joint" type="hinge" axis="0 -1 0" range="0 2.618"/>
              <geom name="forearm_right" class="upper" type="capsule" fromto="0 0 -0.02 0 0 -0.2"
                    size="0.033" mass="0.896"/>
              <body name="hand_right" pos="0 0 -0.22">
                <joint name="wrist_right" class="light_joint" type="hinge" axis="0 -1 0"
                       range="-1.047 1.047"/>
                <geom name="hand_right" class="upper" type="capsule" fromto="0 0 -0.02 0 0 -0.13"
                      size="0.03" mass="0.336"/>
              </body>
            </body>
          </body>
        </body>
      </body>

      <body name="thigh_left" pos="0 0.09 -0.06">
        <joint name="hip_left" class="leg_joint" type="ball" range="0 1.745"/>
        <geom name="thigh_left" class="leg" type="capsule" fromto="0 0 -0.06 0 0 -0.3057"
              size="0.07" mass="5.6"/>
        <body name="shank_left" pos="0 0 -0.3657">
          <joint name="knee_left" class="leg_joint" type="hinge" axis="0 1 0" range="0 2.618"/>
          <geom name="shank_left" class="leg" type="capsule" fromto="0 0 -0.05 0 0 -0.318"
                size="0.05" mass="2.632"/>
          <body name="foot_left" pos="0 0 -0.378">
            <joint name="ankle_left" class="leg_joint" type="ball" range="0 0.785"/>
            <geom name="sole_left" class="sole" pos="0.05 0 -0.0335" size="0.11 0.045 0.025"
                  mass="0.784"/>
          </body>
        </body>
      </body>

      <body name="thigh_right" pos="0 -0.09 -0.06">
        <joint name="hip_right" class="leg_joint" type="ball" range="0 1.745"/>
        <geom name="thigh_right" class="leg" type="capsule" fromto="0 0 -0.06 0 0 -0.3057"
              size="0.07" mass="5.6"/>
        <body name="shank_right" pos="0 0 -0.3657">
          <joint name="knee_right" class="leg_joint" type="hinge" axis="0 1 0" range="0 2.618"/>
          <geom name="shank_right" class="leg" type="capsule" fromto="0 0 -0.05 0 0 -0.318"
                size="0.05" mass="2.632"/>
          <body name="foot_right" pos="0 0 -0.378">
            <joint name="ankle_right" class="leg_joint" type="ball" range="0 0.785"/>
            <geom name="sole_right" class="sole" pos="0.05 0 -0.0335" size="0.11 0.045 0.025"
                  mass="0.784"/>
          </body>
        </body>
      </body>
    </body>
  </worldbody>

  <actuator>
    <motor name="waist_x" joint="waist" gear="1 0 0 0 0 0" ctrlrange="-150 150"/>
    <motor name="waist_y" joint="waist" gear="0 1 0 0 0 0" ctrlrange="-150 150"/>
    <motor name="waist_z" joint="waist" gear="0 0 1 0 0 0" ctrlrange="-150 150"/>
    <motor name="chest_x" joint="chest" gear="1 0 0 0 0 0" ctrlrange="-120 120"/>
    <motor name="chest_y" joint="chest" gear="0 1 0 0 0 0" ctrlrange="-120 120"/>
    <motor name="chest_z" joint="chest" gear="0 0 1 0 0 0" ctrlrange="-120 120"/>
    <motor name="neck_x" joint="neck" gear="1 0 0 0 0 0" ctrlrange="-30 30"/>
    <motor name="neck_y" joint="neck" gear="0 1 0 0 0 0" ctrlrange="-30 30"/>
    <motor name="neck_z" joint="neck" gear="0 0 1 0 0 0" ctrlrange="-30 30"/>
    <motor name="shoulder_left_x" joint="shoulder_left" gear="1 0 0 0 0 0" ctrlrange="-60 60"/>
    <motor name="shoulder_left_y" joint="shoulder_left" gear="0 1 0 0 0 0" ctrlrange="-60 60"/>
    <motor name="shoulder_left_z" joint="shoulder_left" gear="0 0 1 0 0 0" ctrlrange="-60 60"/>
    <motor name="elbow_left" joint="elbow_left" gear="1" ctrlrange="-40 40"/>
    <motor name="wrist_left" joint="wrist_left" gear="1" ctrlrange="-15 15"/>
    <motor name="shoulder_right_x" joint="shoulder_right" gear="1 0 0 0 0 0" ctrlrange="-60 60"/>
    <motor name="shoulder_right_y" joint="shoulder_right" gear="0 1 0 0 0 0" ctrlrange="-60 60"/>
    <motor name="shoulder_right_z" joint="shoulder_right" gear="0 0 1 0 0 0" ctrlrange="-60 60"/>
    <motor name="elbow_right" joint="elbow_right" gear="1" ctrlrange="-40 40"/>
    <motor name="wrist_right" joint="wrist_right" gear="1" ctrlrange="-15 15"/>
    <motor name="hip_left_x" joint="hip_left" gear="1 0 0 0 0 0" ctrlrange="-180 180"/>
    <motor name="hip_left_y" joint="hip_left" gear="0 1 0 0 0 0" ctrlrange="-180 180"/>
    <motor name="hip_left_z" joint="hip_left" gear="0 0 1 0 0 0" ctrlrange="-180 180"/>
    <motor name="knee_left" joint="knee_left" gear="1" ctrlrange="-180 180"/>
    <motor name="ankle_left_x" joint="ankle_left" gear="1 0 0 0 0 0" ctrlrange="-120 120"/>
    <motor name="ankle_left_y" joint="ankle_left" gear="0 1 0 0 0 0" ctrlrange="-120 120"/>
    <motor name="ankle_left_z" joint="ankle_left" gear="0 0 1 0 0 0" ctrlrange="-120 120"/>
    <motor name="hip_right_x" joint="hip_right" gear="1 0 0 0 0 0" ctrlrange="-180 180"/>
    <motor name="hip_right_y" joint="hip_right" gear="0 1 0 0 0 0" ctrlrange="-180 180"/>
    <motor name="hip_right_z" joint="hip_right" gear="0 0 1 0 0 0" ctrlrange="-180 180"/>
    <motor name="knee_right" joint="knee_right" gear="1" ctrlrange="-180 180"/>
    <motor name="ankle_right_x" joint="ankle_right" gear="1 0 0 0 0 0" ctrlrange="-120 120"/>
    <motor name="ankle_right_y" joint="ankle_right" gear="0 1 0 0 0 0" ctrlrange="-120 120"/>
    <motor name="ankle_right_z" joint="ankle_right" gear="0 0 1 0 0 0" ctrlrange="-120 120"/>
  </actuator>

  <keyframe>
    <!-- Default standing pose. Knees 0.25 rad; hips flexed 0.064 rad and ankles dorsiflexed
         0.186 rad (pitch about y) so the trunk is upright, the soles are flat and the CoM x
         lies over the sole centres; shoulders abducted 0.1 rad, elbows 0.3 rad.
         Root height puts the sole bottoms 0.5 mm into the floor.
         qpos layout: root(7) waist(4) chest(4) neck(4)
                      shoulder_left(4) elbow_left wrist_left shoulder_right(4) elbow_right wrist_right
                      hip_left(4) knee_left ankle_left(4) hip_right(4) knee_right ankle_right(4) -->
    <key name="stand" qpos="0 0 0.85443149 1 0 0 0
         1 0 0 0  1 0 0 0  1 0 0 0
         0.99875026 0.049979169 0 0  0.3  0
         0.99875026 -0.049979169 0 0  0.3  0
         0.99948804 0 -0.031994539 0  0.25  0.99567862 0 -0.092865998 0
         0.99948804 0 -0.031994539 0  0.25  0.99567862 0 -0.092865998 0"/>
  </keyframe>
</mujoco>
