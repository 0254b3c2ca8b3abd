<mujoco model="mos">
  <compiler angle="radian"/>

  <option timestep="0.005" integrator="implicitfast" iterations="10" ls_iterations="10">
    <flag island="disable"/>
  </option>

  <asset>
    <texture type="2d" colorspace="auto" name="grid" builtin="checker" rgb1="0.25 0.3 0.35" rgb2="0.35 0.4 0.45" width="256" height="256"/>
    <material name="grid" texture="grid" texrepeat="8 8"/>
  </asset>

  <worldbody>
    <geom name="floor" size="0 0 0.05" type="plane" priority="1" material="grid"/>
    <light name="sun" castshadow="false" pos="0 0 3" type="directional"/>
    <body name="trunk">
      <inertial pos="0 0 0.03" mass="2.1" diaginertia="0.00791 0.00623 0.00518"/>
      <joint name="root" type="free"/>
      <geom size="0.05 0.07 0.08" pos="0 0 0.04" type="box" contype="2" rgba="0.75 0.75 0.8 1"/>
      <site name="imu" size="0.01"/>
      <camera name="track" quat="0.75774 0.652556 0 0" pos="0 -1.01816 0.13706" mode="trackcom"/>
      <body name="neck" pos="0 0 0.095">
        <inertial pos="0 0 0.01" quat="0.5 0.5 -0.5 0.5" mass="0.1" diaginertia="1.5e-05 1.08333e-05 1.08333e-05"/>
        <joint name="head_yaw" range="-1.57 1.57" actuatorfrcrange="-2.5 2.5" armature="0.00497968" damping="0.322986" frictionloss="0.0376612"/>
        <body name="head" pos="0 0 0.02">
          <inertial pos="0 0 0.03" quat="0.5 0.5 -0.5 0.5" mass="0.2" diaginertia="0.000188333 0.000166667 0.000141667"/>
          <joint name="head_pitch" range="-0.8 0.8" actuatorfrcrange="-2.5 2.5" armature="0.00497968" damping="0.322986" frictionloss="0.0376612" axis="0 1 0"/>
          <geom size="0.035 0.04 0.03" pos="0 0 0.03" type="box" contype="2" rgba="0.75 0.75 0.8 1"/>
        </body>
      </body>
      <body name="left_shoulder" pos="0 0.085 0.09">
        <inertial pos="0 0 0" mass="0.08" diaginertia="1.2e-05 1.2e-05 1.2e-05"/>
        <joint name="left_shoulder_pitch" range="-3 3" actuatorfrcrange="-2.5 2.5" armature="0.00497968" damping="0.322986" frictionloss="0.0376612" axis="0 1 0"/>
        <body name="left_upper_arm" pos="0 0.02 0">
          <inertial pos="0 0 -0.045" mass="0.12" diaginertia="9e-05 9e-05 1.8e-05"/>
          <joint name="left_shoulder_roll" range="-0.2 1.6" actuatorfrcrange="-2.5 2.5" armature="0.00497968" damping="0.322986" frictionloss="0.0376612" axis="1 0 0"/>
          <geom size="0.015 0.04" pos="0 0 -0.045" type="cylinder" contype="2" rgba="0.75 0.75 0.8 1"/>
          <body name="left_forearm" pos="0 0 -0.09">
            <inertial pos="0 0 -0.045" mass="0.08" diaginertia="5.85067e-05 5.85067e-05 9.01333e-06"/>
            <joint name="left_elbow" range="-2.2 0.1" actuatorfrcrange="-2.5 2.5" armature="0.00497968" damping="0.322986" frictionloss="0.0376612" axis="0 1 0"/>
            <geom size="0.013 0.04" pos="0 0 -0.045" type="cylinder" contype="2" rgba="0.75 0.75 0.8 1"/>
          </body>
        </body>
      </body>
      <body name="right_shoulder" pos="0 -0.085 0.09">
        <inertial pos="0 0 0" mass="0.08" diaginertia="1.2e-05 1.2e-05 1.2e-05"/>
        <joint name="right_shoulder_pitch" range="-3 3" actuatorfrcrange="-2.5 2.5" armature="0.00497968" damping="0.322986" frictionloss="0.0376612" axis="0 1 0"/>
        <body name="right_upper_arm" pos="0 -0.02 0">
          <inertial pos="0 0 -0.045" mass="0.12" diaginertia="9e-05 9e-05 1.8e-05"/>
          <joint name="right_shoulder_roll" range="-1.6 0.2" actuatorfrcrange="-2.5 2.5" armature="0.00497968" damping="0.322986" frictionloss="0.0376612" axis="1 0 0"/>
          <geom size="0.015 0.04" pos="0 0 -0.045" type="cylinder" contype="2" rgba="0.75 0.75 0.8 1"/>
          <body name="right_forearm" pos="0 0 -0.09">
            <inertial pos="0 0 -0.045" mass="0.08" diaginertia="5.85067e-05 5.85067e-05 9.01333e-06"/>
            <joint name="right_elbow" range="-2.2 0.1" actuatorfrcrange="-2.5 2.5" armature="0.00497968" damping="0.322986" frictionloss="0.0376612" axis="0 1 0"/>
            <geom size="0.013 0.04" pos="0 0 -0.045" type="cylinder" contype="2" rgba="0.75 0.75 0.8 1"/>
          </body>
        </body>
      </body>
      <body name="left_hip_roll_link" pos="0 0.045 -0.05">
        <inertial pos="0 0 -0.01" quat="0.5 0.5 0.5 0.5" mass="0.1" diaginertia="2.08333e-05 2.08333e-05 1.5e-05"/>
        <joint name="left_hip_roll" range="-0.3 0.7" actuatorfrcrange="-8.4 8.4" armature="0.02661" damping="1.65425" frictionloss="0.1035" axis="1 0 0"/>
        <body name="left_thigh_upper" pos="0 0 -0.02">
          <inertial pos="0 0 -0.025" mass="0.25" diaginertia="8.54167e-05 8.54167e-05 6.66667e-05"/>
          <joint name="left_hip_pitch" range="-1.8 0.6" actuatorfrcrange="-6 6" armature="0.0119512" damping="0.678217" frictionloss="0.0903868" axis="0 1 0"/>
          <geom size="0.02 0.025" pos="0 0 -0.025" type="cylinder" contype="4" conaffinity="9" rgba="0.75 0.75 0.8 1"/>
          <body name="left_thigh_lower" pos="0 0 -0.05">
            <inertial pos="0 0 -0.05" mass="0.2" diaginertia="0.000193333 0.000193333 5.33333e-05"/>
            <joint name="left_knee_yaw" range="-0.8 0.8" actuatorfrcrange="-6 6" armature="0.0119512" damping="0.678217" frictionloss="0.0903868"/>
            <geom size="0.02 0.02 0.05" pos="0 0 -0.05" type="box" contype="4" conaffinity="9" rgba="0.75 0.75 0.8 1"/>
            <body name="left_shank" pos="0 0 -0.1">
              <inertial pos="0 0 -0.075" mass="0.2" diaginertia="0.000401667 0.000401667 5.33333e-05"/>
              <joint name="left_knee_pitch" range="-0.05 2.3" actuatorfrcrange="-6 6" armature="0.0119512" damping="0.678217" frictionloss="0.0903868" axis="0 1 0"/>
              <geom size="0.02 0.02 0.065" pos="0 0 -0.075" type="box" contype="4" conaffinity="9" rgba="0.75 0.75 0.8 1"/>
              <body name="left_ankle_link" pos="0 0 -0.15">
                <inertial pos="0 0 0" mass="0.12" diaginertia="1.8e-05 1.8e-05 1.8e-05"/>
                <joint name="left_ankle_pitch" range="-1.2 1" actuatorfrcrange="-6 6" armature="0.0119512" damping="0.678217" frictionloss="0.0903868" axis="0 1 0"/>
                <body name="left_foot">
                  <inertial pos="0.01 0 -0.025" quat="0 0.707107 0 0.707107" mass="0.15" diaginertia="0.000225 0.000185 5e-05"/>
                  <joint name="left_ankle_roll" range="-0.6 0.6" actuatorfrcrange="-8.4 8.4" armature="0.02661" damping="1.65425" frictionloss="0.1035" axis="1 0 0"/>
                  <geom size="0.06 0.03 0.01" pos="0.01 0 -0.025" type="box" contype="4" conaffinity="9" rgba="0.75 0.75 0.8 1"/>
                  <site name="left_touch_0" size="0.065 0.035 0.015" pos="0.01 0 -0.025" type="box" group="4" rgba="0 0 0 0"/>
                  <body name="left_sole" pos="0 0 -0.035">
                    <site name="left_sole"/>
                  </body>
                </body>
              </body>
            </body>
          </body>
        </body>
      </body>
      <body name="right_hip_roll_link" pos="0 -0.045 -0.05">
        <inertial pos="0 0 -0.01" quat="0.5 0.5 0.5 0.5" mass="0.1" diaginertia="2.08333e-05 2.08333e-05 1.5e-05"/>
        <joint name="right_hip_roll" range="-0.7 0.3" actuatorfrcrange="-8.4 8.4" armature="0.02661" damping="1.65425" frictionloss="0.1035" axis="1 0 0"/>
        <body name="right_thigh_upper" pos="0 0 -0.02">
          <inertial pos="0 0 -0.025" mass="0.25" diaginertia="8.54167e-05 8.54167e-05 6.66667e-05"/>
          <joint name="right_hip_pitch" range="-1.8 0.6" actuatorfrcrange="-6 6" armature="0.0119512" damping="0.678217" frictionloss="0.0903868" axis="0 1 0"/>
          <geom size="0.02 0.025" pos="0 0 -0.025" type="cylinder" contype="8" conaffinity="5" rgba="0.75 0.75 0.8 1"/>
          <body name="right_thigh_lower" pos="0 0 -0.05">
            <inertial pos="0 0 -0.05" mass="0.2" diaginertia="0.000193333 0.000193333 5.33333e-05"/>
            <joint name="right_knee_yaw" range="-0.8 0.8" actuatorfrcrange="-6 6" armature="0.0119512" damping="0.678217" frictionloss="0.0903868"/>
            <geom size="0.02 0.02 0.05" pos="0 0 -0.05" type="box" contype="8" conaffinity="5" rgba="0.75 0.75 0.8 1"/>
            <body name="right_shank" pos="0 0 -0.1">
              <inertial pos="0 0 -0.075" mass="0.2" diaginertia="0.000401667 0.000401667 5.33333e-05"/>
              <joint name="right_knee_pitch" range="-0.05 2.3" actuatorfrcrange="-6 6" armature="0.0119512" damping="0.678217" frictionloss="0.0903868" axis="0 1 0"/>
              <geom size="0.02 0.02 0.065" pos="0 0 -0.075" type="box" contype="8" conaffinity="5" rgba="0.75 0.75 0.8 1"/>
              <body name="right_ankle_link" pos="0 0 -0.15">
                <inertial pos="0 0 0" mass="0.12" diaginertia="1.8e-05 1.8e-05 1.8e-05"/>
                <joint name="right_ankle_pitch" range="-1.2 1" actuatorfrcrange="-6 6" armature="0.0119512" damping="0.678217" frictionloss="0.0903868" axis="0 1 0"/>
                <body name="right_foot">
                  <inertial pos="0.01 0 -0.025" quat="0 0.707107 0 0.707107" mass="0.15" diaginertia="0.000225 0.000185 5e-05"/>
                  <joint name="right_ankle_roll" range="-0.6 0.6" actuatorfrcrange="-8.4 8.4" armature="0.02661" damping="1.65425" frictionloss="0.1035" axis="1 0 0"/>
                  <geom size="0.06 0.03 0.01" pos="0.01 0 -0.025" type="box" contype="8" conaffinity="5" rgba="0.75 0.75 0.8 1"/>
                  <site name="right_touch_0" size="0.065 0.035 0.015" pos="0.01 0 -0.025" type="box" group="4" rgba="0 0 0 0"/>
                  <body name="right_sole" pos="0 0 -0.035">
                    <site name="right_sole"/>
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
    <general name="head_yaw" joint="head_yaw" ctrlrange="-1.57 1.57" ctrllimited="true" forcelimited="true" forcerange="-2.05405 2.05405" input="pos" biastype="affine" gainprm="10" biasprm="0 -10"/>
    <general name="head_pitch" joint="head_pitch" ctrlrange="-0.8 0.8" ctrllimited="true" forcelimited="true" forcerange="-2.05405 2.05405" input="pos" biastype="affine" gainprm="10" biasprm="0 -10"/>
    <general name="left_hip_roll" joint="left_hip_roll" ctrlrange="-0.3 0.7" ctrllimited="true" forcelimited="true" forcerange="-8.86745 8.86745" input="pos" biastype="affine" gainprm="40" biasprm="0 -40"/>
    <general name="left_hip_pitch" joint="left_hip_pitch" ctrlrange="-1.8 0.6" ctrllimited="true" forcelimited="true" forcerange="-4.92972 4.92972" input="pos" biastype="affine" gainprm="40" biasprm="0 -40"/>
    <general name="left_knee_yaw" joint="left_knee_yaw" ctrlrange="-0.8 0.8" ctrllimited="true" forcelimited="true" forcerange="-4.92972 4.92972" input="pos" biastype="affine" gainprm="40" biasprm="0 -40"/>
    <general name="left_knee_pitch" joint="left_knee_pitch" ctrlrange="-0.05 2.3" ctrllimited="true" forcelimited="true" forcerange="-4.92972 4.92972" input="pos" biastype="affine" gainprm="40" biasprm="0 -40"/>
    <general name="left_ankle_pitch" joint="left_ankle_pitch" ctrlrange="-1.2 1" ctrllimited="true" forcelimited="true" forcerange="-4.92972 4.92972" input="pos" biastype="affine" gainprm="40" biasprm="0 -40"/>
    <general name="left_ankle_roll" joint="left_ankle_roll" ctrlrange="-0.6 0.6" ctrllimited="true" forcelimited="true" forcerange="-8.86745 8.86745" input="pos" biastype="affine" gainprm="40" biasprm="0 -40"/>
    <general name="left_shoulder_pitch" joint="left_shoulder_pitch" ctrlrange="-3 3" ctrllimited="true" forcelimited="true" forcerange="-2.05405 2.05405" input="pos" biastype="affine" gainprm="10" biasprm="0 -10"/>
    <general name="left_shoulder_roll" joint="left_shoulder_roll" ctrlrange="-0.2 1.6" ctrllimited="true" forcelimited="true" forcerange="-2.05405 2.05405" input="pos" biastype="affine" gainprm="10" biasprm="0 -10"/>
    <general name="left_elbow" joint="left_elbow" ctrlrange="-2.2 0.1" ctrllimited="true" forcelimited="true" forcerange="-2.05405 2.05405" input="pos" biastype="affine" gainprm="10" biasprm="0 -10"/>
    <general name="right_hip_roll" joint="right_hip_roll" ctrlrange="-0.7 0.3" ctrllimited="true" forcelimited="true" forcerange="-8.86745 8.86745" input="pos" biastype="affine" gainprm="40" biasprm="0 -40"/>
    <general name="right_hip_pitch" joint="right_hip_pitch" ctrlrange="-1.8 0.6" ctrllimited="true" forcelimited="true" forcerange="-4.92972 4.92972" input="pos" biastype="affine" gainprm="40" biasprm="0 -40"/>
    <general name="right_knee_yaw" joint="right_knee_yaw" ctrlrange="-0.8 0.8" ctrllimited="true" forcelimited="true" forcerange="-4.92972 4.92972" input="pos" biastype="affine" gainprm="40" biasprm="0 -40"/>
    <general name="right_knee_pitch" joint="right_knee_pitch" ctrlrange="-0.05 2.3" ctrllimited="true" forcelimited="true" forcerange="-4.92972 4.92972" input="pos" biastype="affine" gainprm="40" biasprm="0 -40"/>
    <general name="right_ankle_pitch" joint="right_ankle_pitch" ctrlrange="-1.2 1" ctrllimited="true" forcelimited="true" forcerange="-4.92972 4.92972" input="pos" biastype="affine" gainprm="40" biasprm="0 -40"/>
    <general name="right_ankle_roll" joint="right_ankle_roll" ctrlrange="-0.6 0.6" ctrllimited="true" forcelimited="true" forcerange="-8.86745 8.86745" input="pos" biastype="affine" gainprm="40" biasprm="0 -40"/>
    <general name="right_shoulder_pitch" joint="right_shoulder_pitch" ctrlrange="-3 3" ctrllimited="true" forcelimited="true" forcerange="-2.05405 2.05405" input="pos" biastype="affine" gainprm="10" biasprm="0 -10"/>
    <general name="right_shoulder_roll" joint="right_shoulder_roll" ctrlrange="-1.6 0.2" ctrllimited="true" forcelimited="true" forcerange="-2.05405 2.05405" input="pos" biastype="affine" gainprm="10" biasprm="0 -10"/>
    <general name="right_elbow" joint="right_elbow" ctrlrange="-2.2 0.1" ctrllimited="true" forcelimited="true" forcerange="-2.05405 2.05405" input="pos" biastype="affine" gainprm="10" biasprm="0 -10"/>
  </actuator>

  <sensor>
    <gyro site="imu" name="gyro"/>
    <accelerometer site="imu" name="accelerometer"/>
    <touch site="left_touch_0" name="left_touch_0"/>
    <touch site="right_touch_0" name="right_touch_0"/>
    <contact subtree1="left_hip_roll_link" subtree2="right_hip_roll_link" reduce="mindist" name="legs_contact"/>
  </sensor>
</mujoco>
