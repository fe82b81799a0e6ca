<mujoco model="vine">
  <compiler angle="radian"/>

  <option timestep="0.1" gravity="0 0 0"/>

  <size nkey="1"/>

  <visual>
    <global elevation="-90" offwidth="1280" offheight="960"/>
    <quality shadowsize="0"/>
    <headlight ambient="0.45 0.45 0.45" diffuse="0.55 0.55 0.55" specular="0.1 0.1 0.1"/>
  </visual>

  <default>
    <default class="segment">
      <joint armature="1e-08"/>
      <geom size="0.05 0.04 0" type="capsule" conaffinity="2" condim="1" solref="0.2" solimp="0.9999 0.9999" material="vine"/>
    </default>
    <default class="obstacle">
      <geom type="capsule" contype="2" condim="1" group="3" solref="0.2" solimp="0.9999 0.9999" rgba="0.2 0.4 0.85 0.3"/>
      <default class="obstacle_visual">
        <geom type="cylinder" contype="0" conaffinity="0" group="1" solref="0.02" material="obstacle"/>
      </default>
    </default>
  </default>

  <asset>
    <texture type="2d" colorspace="auto" name="grid" builtin="checker" rgb1="0.93 0.93 0.91" rgb2="0.86 0.86 0.84" width="512" height="512"/>
    <material name="grid" texture="grid" texrepeat="12 12"/>
    <material name="vine" rgba="0.85 0.22 0.15 1"/>
    <material name="obstacle" specular="0" shininess="0" rgba="0.15 0.3 0.75 1"/>
    <material name="base" rgba="0.25 0.25 0.25 1"/>
  </asset>

  <worldbody>
    <geom name="floor" size="7 7 0.1" pos="2 0 -0.3" type="plane" contype="0" conaffinity="0" material="grid"/>
    <camera name="top" pos="2 0 11.5"/>
    <light name="sun" pos="2 0 8" diffuse="0.5 0.5 0.5" type="directional"/>
    <body name="goal" pos="2 0 0" mocap="true">
      <geom name="goal" size="0.1" contype="0" conaffinity="0" group="2" rgba="0.05 0.6 0.15 1"/>
    </body>
    <body name="base">
      <geom name="base" size="0.1 0.15 0.08" pos="-0.1 0 0" type="box" contype="0" conaffinity="0" material="base"/>
    </body>
    <body name="segment_0">
      <inertial pos="0 0 0" mass="1e-08" diaginertia="1e-08 1e-08 1e-08"/>
      <joint name="joint_0" class="segment" stiffness="50" springref="0.02" armature="0.5" damping="5"/>
      <geom name="segment_0" class="segment" pos="0.04 0 0" quat="0.707107 0 0.707107 0" contype="0" conaffinity="0"/>
      <geom name="contact_0" class="segment" pos="0.08 0 0" type="sphere" group="3"/>
      <body name="segment_1" pos="0.08 0 0">
        <inertial pos="0 0 0" mass="1e-08" diaginertia="1e-08 1e-08 1e-08"/>
        <joint name="joint_1" class="segment" stiffness="25" springref="0.04" armature="0.25" damping="2.5"/>
        <geom name="segment_1" class="segment" pos="0.04 0 0" quat="0.707107 0 0.707107 0" contype="0" conaffinity="0"/>
        <geom name="contact_1" class="segment" pos="0.08 0 0" type="sphere" group="3"/>
        <body name="segment_2" pos="0.08 0 0">
          <inertial pos="0 0 0" mass="1e-08" diaginertia="1e-08 1e-08 1e-08"/>
          <joint name="joint_2" class="segment" stiffness="25" springref="0.04" armature="0.25" damping="2.5"/>
          <geom name="segment_2" class="segment" pos="0.04 0 0" quat="0.707107 0 0.707107 0" contype="0" conaffinity="0"/>
          <geom name="contact_2" class="segment" pos="0.08 0 0" type="sphere" group="3"/>
          <body name="segment_3" pos="0.08 0 0">
            <inertial pos="0 0 0" mass="1e-08" diaginertia="1e-08 1e-08 1e-08"/>
            <joint name="joint_3" class="segment" stiffness="25" springref="0.04" armature="0.25" damping="2.5"/>
            <geom name="segment_3" class="segment" pos="0.04 0 0" quat="0.707107 0 0.707107 0" contype="0" conaffinity="0"/>
            <geom name="contact_3" class="segment" pos="0.08 0 0" type="sphere" group="3"/>
            <body name="segment_4" pos="0.08 0 0">
              <inertial pos="0 0 0" mass="1e-08" diaginertia="1e-08 1e-08 1e-08"/>
              <joint name="joint_4" class="segment" stiffness="25" springref="0.04" armature="0.25" damping="2.5"/>
              <geom name="segment_4" class="segment" pos="0.04 0 0" quat="0.707107 0 0.707107 0" contype="0" conaffinity="0"/>
              <geom name="contact_4" class="segment" pos="0.08 0 0" type="sphere" group="3"/>
              <body name="segment_5" pos="0.08 0 0">
                <inertial pos="0 0 0" mass="1e-08" diaginertia="1e-08 1e-08 1e-08"/>
                <joint name="joint_5" class="segment" stiffness="25" springref="0.04" armature="0.25" damping="2.5"/>
                <geom name="segment_5" class="segment" pos="0.04 0 0" quat="0.707107 0 0.707107 0" contype="0" conaffinity="0"/>
                <geom name="contact_5" class="segment" pos="0.08 0 0" type="sphere" group="3"/>
                <body name="segment_6" pos="0.08 0 0">
                  <inertial pos="0 0 0" mass="1e-08" diaginertia="1e-08 1e-08 1e-08"/>
                  <joint name="joint_6" class="segment" stiffness="25" springref="0.04" armature="0.25" damping="2.5"/>
                  <geom name="segment_6" class="segment" pos="0.04 0 0" quat="0.707107 0 0.707107 0" contype="0" conaffinity="0"/>
                  <geom name="contact_6" class="segment" pos="0.08 0 0" type="sphere" group="3"/>
                  <body name="segment_7" pos="0.08 0 0">
                    <inertial pos="0 0 0" mass="1e-08" diaginertia="1e-08 1e-08 1e-08"/>
                    <joint name="joint_7" class="segment" stiffness="25" springref="0.04" armature="0.25" damping="2.5"/>
                    <geom name="segment_7" class="segment" pos="0.04 0 0" quat="0.707107 0 0.707107 0" contype="0" conaffinity="0"/>
                    <geom name="contact_7" class="segment" pos="0.08 0 0" type="sphere" group="3"/>
                    <body name="segment_8" pos="0.08 0 0">
                      <inertial pos="0 0 0" mass="1e-08" diaginertia="1e-08 1e-08 1e-08"/>
                      <joint name="joint_8" class="segment" stiffness="25" springref="0.04" armature="0.25" damping="2.5"/>
                      <geom name="segment_8" class="segment" pos="0.04 0 0" quat="0.707107 0 0.707107 0" contype="0" conaffinity="0"/>
                      <geom name="contact_8" class="segment" pos="0.08 0 0" type="sphere" group="3"/>
                      <body name="segment_9" pos="0.08 0 0">
                        <inertial pos="0 0 0" mass="1e-08" diaginertia="1e-08 1e-08 1e-08"/>
                        <joint name="joint_9" class="segment" stiffness="25" springref="0.04" armature="0.25" damping="2.5"/>
                        <geom name="segment_9" class="segment" pos="0.04 0 0" quat="0.707107 0 0.707107 0" contype="0" conaffinity="0"/>
                        <geom name="contact_9" class="segment" pos="0.08 0 0" type="sphere" group="3"/>
                        <body name="segment_10" pos="0.08 0 0">
                          <inertial pos="0 0 0" mass="1e-08" diaginertia="1e-08 1e-08 1e-08"/>
                          <joint name="joint_10" class="segment" stiffness="25" springref="0.04" armature="0.25" damping="2.5"/>
                          <geom name="segment_10" class="segment" pos="0.04 0 0" quat="0.707107 0 0.707107 0" contype="0" conaffinity="0"/>
                          <geom name="contact_10" class="segment" pos="0.08 0 0" type="sphere" group="3"/>
                          <body name="segment_11" pos="0.08 0 0">
                            <inertial pos="0 0 0" mass="1e-08" diaginertia="1e-08 1e-08 1e-08"/>
                            <joint name="joint_11" class="segment" stiffness="25" springref="0.04" armature="0.25" damping="2.5"/>
                            <geom name="segment_11" class="segment" pos="0.04 0 0" quat="0.707107 0 0.707107 0" contype="0" conaffinity="0"/>
                            <geom name="contact_11" class="segment" pos="0.08 0 0" type="sphere" group="3"/>
                            <body name="segment_12" pos="0.08 0 0">
                              <inertial pos="0 0 0" mass="1e-08" diaginertia="1e-08 1e-08 1e-08"/>
                              <joint name="joint_12" class="segment" stiffness="25" springref="0.04" armature="0.25" damping="2.5"/>
                              <geom name="segment_12" class="segment" pos="0.04 0 0" quat="0.707107 0 0.707107 0" contype="0" conaffinity="0"/>
                              <geom name="contact_12" class="segment" pos="0.08 0 0" type="sphere" group="3"/>
                              <body name="segment_13" pos="0.08 0 0">
                                <inertial pos="0 0 0" mass="1e-08" diaginertia="1e-08 1e-08 1e-08"/>
                                <joint name="joint_13" class="segment" stiffness="25" springref="0.04" armature="0.25" damping="2.5"/>
                                <geom name="segment_13" class="segment" pos="0.04 0 0" quat="0.707107 0 0.707107 0" contype="0" conaffinity="0"/>
                                <geom name="contact_13" class="segment" pos="0.08 0 0" type="sphere" group="3"/>
                                <body name="segment_14" pos="0.08 0 0">
                                  <inertial pos="0 0 0" mass="1e-08" diaginertia="1e-08 1e-08 1e-08"/>
                                  <joint name="joint_14" class="segment" stiffness="25" springref="0.04" armature="0.25" damping="2.5"/>
                                  <geom name="segment_14" class="segment" pos="0.04 0 0" quat="0.707107 0 0.707107 0" contype="0" conaffinity="0"/>
                                  <geom name="contact_14" class="segment" pos="0.08 0 0" type="sphere" group="3"/>
                                  <body name="segment_15" pos="0.08 0 0">
                                    <inertial pos="0 0 0" mass="1e-08" diaginertia="1e-08 1e-08 1e-08"/>
                                    <joint name="joint_15" class="segment" stiffness="25" springref="0.04" armature="0.25" damping="2.5"/>
                                    <geom name="segment_15" class="segment" pos="0.04 0 0" quat="0.707107 0 0.707107 0" contype="0" conaffinity="0"/>
                                    <geom name="contact_15" class="segment" pos="0.08 0 0" type="sphere" group="3"/>
                                    <body name="segment_16" pos="0.08 0 0">
                                      <inertial pos="0 0 0" mass="1e-08" diaginertia="1e-08 1e-08 1e-08"/>
                                      <joint name="joint_16" class="segment" stiffness="25" springref="0.04" armature="0.25" damping="2.5"/>
                                      <geom name="segment_16" class="segment" pos="0.04 0 0" quat="0.707107 0 0.707107 0" contype="0" conaffinity="0"/>
                                      <geom name="contact_16" class="segment" pos="0.08 0 0" type="sphere" group="3"/>
                                      <body name="segment_17" pos="0.08 0 0">
                                        <inertial pos="0 0 0" mass="1e-08" diaginertia="1e-08 1e-08 1e-08"/>
                                        <joint name="joint_17" class="segment" stiffness="25" springref="0.04" armature="0.25" damping="2.5"/>
                                        <geom name="segment_17" class="segment" pos="0.04 0 0" quat="0.707107 0 0.707107 0" contype="0" conaffinity="0"/>
                                        <geom name="contact_17" class="segment" pos="0.08 0 0" type="sphere" group="3"/>
                                        <body name="segment_18" pos="0.08 0 0">
                                          <inertial pos="0 0 0" mass="1e-08" diaginertia="1e-08 1e-08 1e-08"/>
                                          <joint name="joint_18" class="segment" stiffness="25" springref="0.04" armature="0.25" damping="2.5"/>
                                          <geom name="segment_18" class="segment" pos="0.04 0 0" quat="0.707107 0 0.707107 0" contype="0" conaffinity="0"/>
                                          <geom name="contact_18" class="segment" pos="0.08 0 0" type="sphere" group="3"/>
                                          <body name="segment_19" pos="0.08 0 0">
                                            <inertial pos="0 0 0" mass="1e-08" diaginertia="1e-08 1e-08 1e-08"/>
                                            <joint name="joint_19" class="segment" stiffness="25" springref="0.04" armature="0.25" damping="2.5"/>
                                            <geom name="segment_19" class="segment" pos="0.04 0 0" quat="0.707107 0 0.707107 0" contype="0" conaffinity="0"/>
                                            <geom name="contact_19" class="segment" pos="0.08 0 0" type="sphere" group="3"/>
                                            <body name="segment_20" pos="0.08 0 0">
                                              <inertial pos="0 0 0" mass="1e-08" diaginertia="1e-08 1e-08 1e-08"/>
                                              <joint name="joint_20" class="segment" stiffness="25" springref="0.04" armature="0.25" damping="2.5"/>
                                              <geom name="segment_20" class="segment" pos="0.04 0 0" quat="0.707107 0 0.707107 0" contype="0" conaffinity="0"/>
                                              <geom name="contact_20" class="segment" pos="0.08 0 0" type="sphere" group="3"/>
                                              <body name="segment_21" pos="0.08 0 0">
                                                <inertial pos="0 0 0" mass="1e-08" diaginertia="1e-08 1e-08 1e-08"/>
                                                <joint name="joint_21" class="segment" stiffness="25" springref="0.04" armature="0.25" damping="2.5"/>
                                                <geom name="segment_21" class="segment" pos="0.04 0 0" quat="0.707107 0 0.707107 0" contype="0" conaffinity="0"/>
                                                <geom name="contact_21" class="segment" pos="0.08 0 0" type="sphere" group="3"/>
                                                <body name="segment_22" pos="0.08 0 0">
                                                  <inertial pos="0 0 0" mass="1e-08" diaginertia="1e-08 1e-08 1e-08"/>
                                                  <joint name="joint_22" class="segment" stiffness="25" springref="0.04" armature="0.25" damping="2.5"/>
                                                  <geom name="segment_22" class="segment" pos="0.04 0 0" quat="0.707107 0 0.707107 0" contype="0" conaffinity="0"/>
                                                  <geom name="contact_22" class="segment" pos="0.08 0 0" type="sphere" group="3"/>
                                                  <body name="segment_23" pos="0.08 0 0">
                                                    <inertial pos="0 0 0" mass="1e-08" diaginertia="1e-08 1e-08 1e-08"/>
                                                    <joint name="joint_23" class="segment" stiffness="25" springref="0.04" armature="0.25" damping="2.5"/>
                                                    <geom name="segment_23" class="segment" pos="0.04 0 0" quat="0.707107 0 0.707107 0" contype="0" conaffinity="0"/>
                                                    <geom name="contact_23" class="segment" pos="0.08 0 0" type="sphere" group="3"/>
                                                    <body name="segment_24" pos="0.08 0 0">
                                                      <inertial pos="0 0 0" mass="1e-08" diaginertia="1e-08 1e-08 1e-08"/>
                                                      <joint name="joint_24" class="segment" stiffness="25" springref="0.04" armature="0.25" damping="2.5"/>
                                                      <geom name="segment_24" class="segment" pos="0.04 0 0" quat="0.707107 0 0.707107 0" contype="0" conaffinity="0"/>
                                                      <geom name="contact_24" class="segment" pos="0.08 0 0" type="sphere" group="3"/>
                                                      <body name="segment_25" pos="0.08 0 0">
                                                        <inertial pos="0 0 0" mass="1e-08" diaginertia="1e-08 1e-08 1e-08"/>
                                                        <joint name="joint_25" class="segment" stiffness="25" springref="0.04" armature="0.25" damping="2.5"/>
                                                        <geom name="segment_25" class="segment" pos="0.04 0 0" quat="0.707107 0 0.707107 0" contype="0" conaffinity="0"/>
                                                        <geom name="contact_25" class="segment" pos="0.08 0 0" type="sphere" group="3"/>
                                                        <body name="segment_26" pos="0.08 0 0">
                                                          <inertial pos="0 0 0" mass="1e-08" diaginertia="1e-08 1e-08 1e-08"/>
                                                          <joint name="joint_26" class="segment" stiffness="25" springref="0.04" armature="0.25" damping="2.5"/>
                                                          <geom name="segment_26" class="segment" pos="0.04 0 0" quat="0.707107 0 0.707107 0" contype="0" conaffinity="0"/>
                                                          <geom name="contact_26" class="segment" pos="0.08 0 0" type="sphere" group="3"/>
                                                          <body name="segment_27" pos="0.08 0 0">
                                                            <inertial pos="0 0 0" mass="1e-08" diaginertia="1e-08 1e-08 1e-08"/>
                                                            <joint name="joint_27" class="segment" stiffness="25" springref="0.04" armature="0.25" damping="2.5"/>
                                                            <geom name="segment_27" class="segment" pos="0.04 0 0" quat="0.707107 0 0.707107 0" contype="0" conaffinity="0"/>
                                                            <geom name="contact_27" class="segment" pos="0.08 0 0" type="sphere" group="3"/>
                                                            <body name="segment_28" pos="0.08 0 0">
                                                              <inertial pos="0 0 0" mass="1e-08" diaginertia="1e-08 1e-08 1e-08"/>
                                                              <joint name="joint_28" class="segment" stiffness="25" springref="0.04" armature="0.25" damping="2.5"/>
                                                              <geom name="segment_28" class="segment" pos="0.04 0 0" quat="0.707107 0 0.707107 0" contype="0" conaffinity="0"/>
                                                              <geom name="contact_28" class="segment" pos="0.08 0 0" type="sphere" group="3"/>
                                                              <body name="segment_29" pos="0.08 0 0">
                                                                <inertial pos="0 0 0" mass="1e-08" diaginertia="1e-08 1e-08 1e-08"/>
                                                                <joint name="joint_29" class="segment" stiffness="25" springref="0.04" armature="0.25" damping="2.5"/>
                                                                <geom name="segment_29" class="segment" pos="0.04 0 0" quat="0.707107 0 0.707107 0" contype="0" conaffinity="0"/>
                                                                <geom name="contact_29" class="segment" pos="0.08 0 0" type="sphere" group="3"/>
                                                                <body name="segment_30" pos="0.08 0 0">
                                                                  <inertial pos="0 0 0" mass="1e-08" diaginertia="1e-08 1e-08 1e-08"/>
                                                                  <joint name="joint_30" class="segment" stiffness="25" springref="0.04" armature="0.25" damping="2.5"/>
                                                                  <geom name="segment_30" class="segment" pos="0.04 0 0" quat="0.707107 0 0.707107 0" contype="0" conaffinity="0"/>
                                                                  <geom name="contact_30" class="segment" pos="0.08 0 0" type="sphere" group="3"/>
                                                                  <body name="segment_31" pos="0.08 0 0">
                                                                    <inertial pos="0 0 0" mass="1e-08" diaginertia="1e-08 1e-08 1e-08"/>
                                                                    <joint name="joint_31" class="segment" stiffness="25" springref="0.04" armature="0.25" damping="2.5"/>
                                                                    <geom name="segment_31" class="segment" pos="0.04 0 0" quat="0.707107 0 0.707107 0" contype="0" conaffinity="0"/>
                                                                    <geom name="contact_31" class="segment" pos="0.08 0 0" type="sphere" group="3"/>
                                                                    <body name="segment_32" pos="0.08 0 0">
                                                                      <inertial pos="0 0 0" mass="1e-08" diaginertia="1e-08 1e-08 1e-08"/>
                                                                      <joint name="joint_32" class="segment" stiffness="25" springref="0.04" armature="0.25" damping="2.5"/>
                                                                      <geom name="segment_32" class="segment" pos="0.04 0 0" quat="0.707107 0 0.707107 0" contype="0" conaffinity="0"/>
                                                                      <geom name="contact_32" class="segment" pos="0.08 0 0" type="sphere" group="3"/>
                                                                      <body name="segment_33" pos="0.08 0 0">
                                                                        <inertial pos="0 0 0" mass="1e-08" diaginertia="1e-08 1e-08 1e-08"/>
                                                                        <joint name="joint_33" class="segment" stiffness="25" springref="0.04" armature="0.25" damping="2.5"/>
                                                                        <geom name="segment_33" class="segment" pos="0.04 0 0" quat="0.707107 0 0.707107 0" contype="0" conaffinity="0"/>
                                                                        <geom name="contact_33" class="segment" pos="0.08 0 0" type="sphere" group="3"/>
                                                                        <body name="segment_34" pos="0.08 0 0">
                                                                          <inertial pos="0 0 0" mass="1e-08" diaginertia="1e-08 1e-08 1e-08"/>
                                                                          <joint name="joint_34" class="segment" stiffness="25" springref="0.04" armature="0.25" damping="2.5"/>
                                                                          <geom name="segment_34" class="segment" pos="0.04 0 0" quat="0.707107 0 0.707107 0" contype="0" conaffinity="0"/>
                                                                          <geom name="contact_34" class="segment" pos="0.08 0 0" type="sphere" group="3"/>
                                                                          <body name="segment_35" pos="0.08 0 0">
                                                                            <inertial pos="0 0 0" mass="1e-08" diaginertia="1e-08 1e-08 1e-08"/>
                                                                            <joint name="joint_35" class="segment" stiffness="25" springref="0.04" armature="0.25" damping="2.5"/>
                                                                            <geom name="segment_35" class="segment" pos="0.04 0 0" quat="0.707107 0 0.707107 0" contype="0" conaffinity="0"/>
                                                                            <geom name="contact_35" class="segment" pos="0.08 0 0" type="sphere" group="3"/>
                                                                            <body name="segment_36" pos="0.08 0 0">
                                                                              <inertial pos="0 0 0" mass="1e-08" diaginertia="1e-08 1e-08 1e-08"/>
                                                                              <joint name="joint_36" class="segment" stiffness="25" springref="0.04" armature="0.25" damping="2.5"/>
                                                                              <geom name="segment_36" class="segment" pos="0.04 0 0" quat="0.707107 0 0.707107 0" contype="0" conaffinity="0"/>
                                                                              <geom name="contact_36" class="segment" pos="0.08 0 0" type="sphere" group="3"/>
                                                                              <body name="segment_37" pos="0.08 0 0">
                                                                                <inertial pos="0 0 0" mass="1e-08" diaginertia="1e-08 1e-08 1e-08"/>
                                                                                <joint name="joint_37" class="segment" stiffness="33.3333" springref="0.03" armature="0.333333" damping="3.33333"/>
                                                                                <geom name="segment_37" class="segment" size="0.05 0.02" pos="0.02 0 0" quat="0.707107 0 0.707107 0" contype="0" conaffinity="0"/>
                                                                                <geom name="contact_37" class="segment" pos="0.04 0 0" type="sphere" group="3"/>
                                                                                <body name="segment_38" pos="0.04 0 0">
                                                                                  <inertial pos="0 0 0" mass="1e-08" diaginertia="1e-08 1e-08 1e-08"/>
                                                                                  <joint name="joint_38" class="segment" stiffness="25" armature="0.25" damping="2.5"/>
                                                                                  <geom name="segment_38" class="segment" size="0.05 1e-06" pos="1e-06 0 0" quat="0.707107 0 0.707107 0" contype="0" conaffinity="0"/>
                                                                                  <geom name="contact_38" class="segment" pos="2e-06 0 0" type="sphere" contype="0" conaffinity="0" group="3"/>
                                                                                  <body name="segment_39">
                                                                                    <inertial pos="0 0 0" mass="1e-08" diaginertia="1e-08 1e-08 1e-08"/>
                                                                                    <joint name="joint_39" class="segment" stiffness="25" armature="0.25" damping="2.5"/>
                                                                                    <geom name="segment_39" class="segment" size="0.05 1e-06" pos="1e-06 0 0" quat="0.707107 0 0.707107 0" contype="0" conaffinity="0"/>
                                                                                    <geom name="contact_39" class="segment" pos="2e-06 0 0" type="sphere" contype="0" conaffinity="0" group="3"/>
                                                                                    <body name="segment_40">
                                                                                      <inertial pos="0 0 0" mass="1e-08" diaginertia="1e-08 1e-08 1e-08"/>
                                                                                      <joint name="joint_40" class="segment" stiffness="25" armature="0.25" damping="2.5"/>
                                                                                      <geom name="segment_40" class="segment" size="0.05 1e-06" pos="1e-06 0 0" quat="0.707107 0 0.707107 0" contype="0" conaffinity="0"/>
                                                                                      <geom name="contact_40" class="segment" pos="2e-06 0 0" type="sphere" contype="0" conaffinity="0" group="3"/>
                                                                                      <body name="segment_41">
                                                                                        <inertial pos="0 0 0" mass="1e-08" diaginertia="1e-08 1e-08 1e-08"/>
                                                                                        <joint name="joint_41" class="segment" stiffness="25" armature="0.25" damping="2.5"/>
                                                                                        <geom name="segment_41" class="segment" size="0.05 1e-06" pos="1e-06 0 0" quat="0.707107 0 0.707107 0" contype="0" conaffinity="0"/>
                                                                                        <geom name="contact_41" class="segment" pos="2e-06 0 0" type="sphere" contype="0" conaffinity="0" group="3"/>
                                                                                        <body name="segment_42">
                                                                                          <inertial pos="0 0 0" mass="1e-08" diaginertia="1e-08 1e-08 1e-08"/>
                                                                                          <joint name="joint_42" class="segment" stiffness="25" armature="0.25" damping="2.5"/>
                                                                                          <geom name="segment_42" class="segment" size="0.05 1e-06" pos="1e-06 0 0" quat="0.707107 0 0.707107 0" contype="0" conaffinity="0"/>
                                                                                          <geom name="contact_42" class="segment" pos="2e-06 0 0" type="sphere" contype="0" conaffinity="0" group="3"/>
                                                                                          <body name="segment_43">
                                                                                            <inertial pos="0 0 0" mass="1e-08" diaginertia="1e-08 1e-08 1e-08"/>
                                                                                            <joint name="joint_43" class="segment" stiffness="25" armature="0.25" damping="2.5"/>
                                                                                            <geom name="segment_43" class="segment" size="0.05 1e-06" pos="1e-06 0 0" quat="0.707107 0 0.707107 0" contype="0" conaffinity="0"/>
                                                                                            <geom name="contact_43" class="segment" pos="2e-06 0 0" type="sphere" contype="0" conaffinity="0" group="3"/>
                                                                                            <body name="segment_44">
                                                                                              <inertial pos="0 0 0" mass="1e-08" diaginertia="1e-08 1e-08 1e-08"/>
                                                                                              <joint name="joint_44" class="segment" stiffness="25" armature="0.25" damping="2.5"/>
                                                                                              <geom name="segment_44" class="segment" size="0.05 1e-06" pos="1e-06 0 0" quat="0.707107 0 0.707107 0" contype="0" conaffinity="0"/>
                                                                                              <geom name="contact_44" class="segment" pos="2e-06 0 0" type="sphere" contype="0" conaffinity="0" group="3"/>
                                                                                              <body name="segment_45">
                                                                                                <inertial pos="0 0 0" mass="1e-08" diaginertia="1e-08 1e-08 1e-08"/>
                                                                                                <joint name="joint_45" class="segment" stiffness="25" armature="0.25" damping="2.5"/>
                                                                                                <geom name="segment_45" class="segment" size="0.05 1e-06" pos="1e-06 0 0" quat="0.707107 0 0.707107 0" contype="0" conaffinity="0"/>
                                                                                                <geom name="contact_45" class="segment" pos="2e-06 0 0" type="sphere" contype="0" conaffinity="0" group="3"/>
                                                                                                <body name="segment_46">
                                                                                                  <inertial pos="0 0 0" mass="1e-08" diaginertia="1e-08 1e-08 1e-08"/>
                                                                                                  <joint name="joint_46" class="segment" stiffness="25" armature="0.25" damping="2.5"/>
                                                                                                  <geom name="segment_46" class="segment" size="0.05 1e-06" pos="1e-06 0 0" quat="0.707107 0 0.707107 0" contype="0" conaffinity="0"/>
                                                                                                  <geom name="contact_46" class="segment" pos="2e-06 0 0" type="sphere" contype="0" conaffinity="0" group="3"/>
                                                                                                  <body name="segment_47">
                                                                                                    <inertial pos="0 0 0" mass="1e-08" diaginertia="1e-08 1e-08 1e-08"/>
                                                                                                    <joint name="joint_47" class="segment" stiffness="25" armature="0.25" damping="2.5"/>
                                                                                                    <geom name="segment_47" class="segment" size="0.05 1e-06" pos="1e-06 0 0" quat="0.707107 0 0.707107 0" contype="0" conaffinity="0"/>
                                                                                                    <geom name="contact_47" class="segment" pos="2e-06 0 0" type="sphere" contype="0" conaffinity="0" group="3"/>
                                                                                                    <body name="segment_48">
                                                                                                      <inertial pos="0 0 0" mass="1e-08" diaginertia="1e-08 1e-08 1e-08"/>
                                                                                                      <joint name="joint_48" class="segment" stiffness="25" armature="0.25" damping="2.5"/>
                                                                                                      <geom name="segment_48" class="segment" size="0.05 1e-06" pos="1e-06 0 0" quat="0.707107 0 0.707107 0" contype="0" conaffinity="0"/>
                                                                                                      <geom name="contact_48" class="segment" pos="2e-06 0 0" type="sphere" contype="0" conaffinity="0" group="3"/>
                                                                                                      <body name="segment_49">
                                                                                                        <inertial pos="0 0 0" mass="1e-08" diaginertia="1e-08 1e-08 1e-08"/>
                                                                                                        <joint name="joint_49" class="segment" stiffness="25" armature="0.25" damping="2.5"/>
                                                                                                        <geom name="segment_49" class="segment" size="0.05 1e-06" pos="1e-06 0 0" quat="0.707107 0 0.707107 0" contype="0" conaffinity="0"/>
                                                                                                        <geom name="contact_49" class="segment" pos="2e-06 0 0" type="sphere" contype="0" conaffinity="0" group="3"/>
                                                                                                        <body name="segment_50">
                                                                                                          <inertial pos="0 0 0" mass="1e-08" diaginertia="1e-08 1e-08 1e-08"/>
                                                                                                          <joint name="joint_50" class="segment" stiffness="25" armature="0.25" damping="2.5"/>
                                                                                                          <geom name="segment_50" class="segment" size="0.05 1e-06" pos="1e-06 0 0" quat="0.707107 0 0.707107 0" contype="0" conaffinity="0"/>
                                                                                                          <geom name="contact_50" class="segment" pos="2e-06 0 0" type="sphere" contype="0" conaffinity="0" group="3"/>
                                                                                                          <body name="segment_51">
                                                                                                            <inertial pos="0 0 0" mass="1e-08" diaginertia="1e-08 1e-08 1e-08"/>
                                                                                                            <joint name="joint_51" class="segment" stiffness="25" armature="0.25" damping="2.5"/>
                                                                                                            <geom name="segment_51" class="segment" size="0.05 1e-06" pos="1e-06 0 0" quat="0.707107 0 0.707107 0" contype="0" conaffinity="0"/>
                                                                                                            <geom name="contact_51" class="segment" pos="2e-06 0 0" type="sphere" contype="0" conaffinity="0" group="3"/>
                                                                                                            <body name="segment_52">
                                                                                                              <inertial pos="0 0 0" mass="1e-08" diaginertia="1e-08 1e-08 1e-08"/>
                                                                                                              <joint name="joint_52" class="segment" stiffness="25" armature="0.25" damping="2.5"/>
                                                                                                              <geom name="segment_52" class="segment" size="0.05 1e-06" pos="1e-06 0 0" quat="0.707107 0 0.707107 0" contype="0" conaffinity="0"/>
                                                                                                              <geom name="contact_52" class="segment" pos="2e-06 0 0" type="sphere" contype="0" conaffinity="0" group="3"/>
                                                                                                              <body name="segment_53">
                                                                                                                <inertial pos="0 0 0" mass="1e-08" diaginertia="1e-08 1e-08 1e-08"/>
                                                                                                                <joint name="joint_53" class="segment" stiffness="25" armature="0.25" damping="2.5"/>
                                                                                                                <geom name="segment_53" class="segment" size="0.05 1e-06" pos="1e-06 0 0" quat="0.707107 0 0.707107 0" contype="0" conaffinity="0"/>
                                                                                                                <geom name="contact_53" class="segment" pos="2e-06 0 0" type="sphere" contype="0" conaffinity="0" group="3"/>
                                                                                                                <body name="segment_54">
                                                                                                                  <inertial pos="0 0 0" mass="1e-08" diaginertia="1e-08 1e-08 1e-08"/>
                                                                                                                  <joint name="joint_54" class="segment" stiffness="25" armature="0.25" damping="2.5"/>
                                                                                                                  <geom name="segment_54" class="segment" size="0.05 1e-06" pos="1e-06 0 0" quat="0.707107 0 0.707107 0" contype="0" conaffinity="0"/>
                                                                                                                  <geom name="contact_54" class="segment" pos="2e-06 0 0" type="sphere" contype="0" conaffinity="0" group="3"/>
                                                                                                                  <body name="segment_55">
                                                                                                                    <inertial pos="0 0 0" mass="1e-08" diaginertia="1e-08 1e-08 1e-08"/>
                                                                                                                    <joint name="joint_55" class="segment" stiffness="25" armature="0.25" damping="2.5"/>
                                                                                                                    <geom name="segment_55" class="segment" size="0.05 1e-06" pos="1e-06 0 0" quat="0.707107 0 0.707107 0" contype="0" conaffinity="0"/>
                                                                                                                    <geom name="contact_55" class="segment" pos="2e-06 0 0" type="sphere" contype="0" conaffinity="0" group="3"/>
                                                                                                                    <body name="segment_56">
                                                                                                                      <inertial pos="0 0 0" mass="1e-08" diaginertia="1e-08 1e-08 1e-08"/>
                                                                                                                      <joint name="joint_56" class="segment" stiffness="25" armature="0.25" damping="2.5"/>
                                                                                                                      <geom name="segment_56" class="segment" size="0.05 1e-06" pos="1e-06 0 0" quat="0.707107 0 0.707107 0" contype="0" conaffinity="0"/>
                                                                                                                      <geom name="contact_56" class="segment" pos="2e-06 0 0" type="sphere" contype="0" conaffinity="0" group="3"/>
                                                                                                                      <body name="segment_57">
                                                                                                                        <inertial pos="0 0 0" mass="1e-08" diaginertia="1e-08 1e-08 1e-08"/>
                                                                                                                        <joint name="joint_57" class="segment" stiffness="25" armature="0.25" damping="2.5"/>
                                                                                                                        <geom name="segment_57" class="segment" size="0.05 1e-06" pos="1e-06 0 0" quat="0.707107 0 0.707107 0" contype="0" conaffinity="0"/>
                                                                                                                        <geom name="contact_57" class="segment" pos="2e-06 0 0" type="sphere" contype="0" conaffinity="0" group="3"/>
                                                                                                                        <body name="segment_58">
                                                                                                                          <inertial pos="0 0 0" mass="1e-08" diaginertia="1e-08 1e-08 1e-08"/>
                                                                                                                          <joint name="joint_58" class="segment" stiffness="25" armature="0.25" damping="2.5"/>
                                                                                                                          <geom name="segment_58" class="segment" size="0.05 1e-06" pos="1e-06 0 0" quat="0.707107 0 0.707107 0" contype="0" conaffinity="0"/>
                                                                                                                          <geom name="contact_58" class="segment" pos="2e-06 0 0" type="sphere" contype="0" conaffinity="0" group="3"/>
                                                                                                                          <body name="segment_59">
                                                                                                                            <inertial pos="0 0 0" mass="1e-08" diaginertia="1e-08 1e-08 1e-08"/>
                                                                                                                            <joint name="joint_59" class="segment" stiffness="25" armature="0.25" damping="2.5"/>
                                                                                                                            <geom name="segment_59" class="segment" size="0.05 1e-06" pos="1e-06 0 0" quat="0.707107 0 0.707107 0" contype="0" conaffinity="0"/>
                                                                                                                            <geom name="contact_59" class="segment" pos="2e-06 0 0" type="sphere" contype="0" conaffinity="0" group="3"/>
                                                                                                                            <body name="segment_60">
                                                                                                                              <inertial pos="0 0 0" mass="1e-08" diaginertia="1e-08 1e-08 1e-08"/>
                                                                                                                              <joint name="joint_60" class="segment" stiffness="25" armature="0.25" damping="2.5"/>
                                                                                                                              <geom name="segment_60" class="segment" size="0.05 1e-06" pos="1e-06 0 0" quat="0.707107 0 0.707107 0" contype="0" conaffinity="0"/>
                                                                                                                              <geom name="contact_60" class="segment" pos="2e-06 0 0" type="sphere" contype="0" conaffinity="0" group="3"/>
                                                                                                                              <body name="segment_61">
                                                                                                                                <inertial pos="0 0 0" mass="1e-08" diaginertia="1e-08 1e-08 1e-08"/>
                                                                                                                                <joint name="joint_61" class="segment" stiffness="25" armature="0.25" damping="2.5"/>
                                                                                                                                <geom name="segment_61" class="segment" size="0.05 1e-06" pos="1e-06 0 0" quat="0.707107 0 0.707107 0" contype="0" conaffinity="0"/>
                                                                                                                                <geom name="contact_61" class="segment" pos="2e-06 0 0" type="sphere" contype="0" conaffinity="0" group="3"/>
                                                                                                                                <body name="segment_62">
                                                                                                                                  <inertial pos="0 0 0" mass="1e-08" diaginertia="1e-08 1e-08 1e-08"/>
                                                                                                                                  <joint name="joint_62" class="segment" stiffness="25" armature="0.25" damping="2.5"/>
                                                                                                                                  <geom name="segment_62" class="segment" size="0.05 1e-06" pos="1e-06 0 0" quat="0.707107 0 0.707107 0" contype="0" conaffinity="0"/>
                                                                                                                                  <geom name="contact_62" class="segment" pos="2e-06 0 0" type="sphere" contype="0" conaffinity="0" group="3"/>
                                                                                                                                  <body name="tip">
                                                                                                                                    <site name="tip" size="0.025" rgba="1 1 0 1"/>
                                                                                                                                    <camera name="track" pos="0 0 4" mode="track"/>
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

  <tendon>
    <fixed name="bend_0" stiffness="0.25" damping="0.025" armature="0.0025" springlength="0">
      <joint joint="joint_0" coef="-25"/>
      <joint joint="joint_1" coef="12.5"/>
    </fixed>
    <fixed name="bend_1" stiffness="0.25" damping="0.025" armature="0.0025" springlength="0">
      <joint joint="joint_1" coef="-12.5"/>
      <joint joint="joint_2" coef="12.5"/>
    </fixed>
    <fixed name="bend_2" stiffness="0.25" damping="0.025" armature="0.0025" springlength="0">
      <joint joint="joint_2" coef="-12.5"/>
      <joint joint="joint_3" coef="12.5"/>
    </fixed>
    <fixed name="bend_3" stiffness="0.25" damping="0.025" armature="0.0025" springlength="0">
      <joint joint="joint_3" coef="-12.5"/>
      <joint joint="joint_4" coef="12.5"/>
    </fixed>
    <fixed name="bend_4" stiffness="0.25" damping="0.025" armature="0.0025" springlength="0">
      <joint joint="joint_4" coef="-12.5"/>
      <joint joint="joint_5" coef="12.5"/>
    </fixed>
    <fixed name="bend_5" stiffness="0.25" damping="0.025" armature="0.0025" springlength="0">
      <joint joint="joint_5" coef="-12.5"/>
      <joint joint="joint_6" coef="12.5"/>
    </fixed>
    <fixed name="bend_6" stiffness="0.25" damping="0.025" armature="0.0025" springlength="0">
      <joint joint="joint_6" coef="-12.5"/>
      <joint joint="joint_7" coef="12.5"/>
    </fixed>
    <fixed name="bend_7" stiffness="0.25" damping="0.025" armature="0.0025" springlength="0">
      <joint joint="joint_7" coef="-12.5"/>
      <joint joint="joint_8" coef="12.5"/>
    </fixed>
    <fixed name="bend_8" stiffness="0.25" damping="0.025" armature="0.0025" springlength="0">
      <joint joint="joint_8" coef="-12.5"/>
      <joint joint="joint_9" coef="12.5"/>
    </fixed>
    <fixed name="bend_9" stiffness="0.25" damping="0.025" armature="0.0025" springlength="0">
      <joint joint="joint_9" coef="-12.5"/>
      <joint joint="joint_10" coef="12.5"/>
    </fixed>
    <fixed name="bend_10" stiffness="0.25" damping="0.025" armature="0.0025" springlength="0">
      <joint joint="joint_10" coef="-12.5"/>
      <joint joint="joint_11" coef="12.5"/>
    </fixed>
    <fixed name="bend_11" stiffness="0.25" damping="0.025" armature="0.0025" springlength="0">
      <joint joint="joint_11" coef="-12.5"/>
      <joint joint="joint_12" coef="12.5"/>
    </fixed>
    <fixed name="bend_12" stiffness="0.25" damping="0.025" armature="0.0025" springlength="0">
      <joint joint="joint_12" coef="-12.5"/>
      <joint joint="joint_13" coef="12.5"/>
    </fixed>
    <fixed name="bend_13" stiffness="0.25" damping="0.025" armature="0.0025" springlength="0">
      <joint joint="joint_13" coef="-12.5"/>
      <joint joint="joint_14" coef="12.5"/>
    </fixed>
    <fixed name="bend_14" stiffness="0.25" damping="0.025" armature="0.0025" springlength="0">
      <joint joint="joint_14" coef="-12.5"/>
      <joint joint="joint_15" coef="12.5"/>
    </fixed>
    <fixed name="bend_15" stiffness="0.25" damping="0.025" armature="0.0025" springlength="0">
      <joint joint="joint_15" coef="-12.5"/>
      <joint joint="joint_16" coef="12.5"/>
    </fixed>
    <fixed name="bend_16" stiffness="0.25" damping="0.025" armature="0.0025" springlength="0">
      <joint joint="joint_16" coef="-12.5"/>
      <joint joint="joint_17" coef="12.5"/>
    </fixed>
    <fixed name="bend_17" stiffness="0.25" damping="0.025" armature="0.0025" springlength="0">
      <joint joint="joint_17" coef="-12.5"/>
      <joint joint="joint_18" coef="12.5"/>
    </fixed>
    <fixed name="bend_18" stiffness="0.25" damping="0.025" armature="0.0025" springlength="0">
      <joint joint="joint_18" coef="-12.5"/>
      <joint joint="joint_19" coef="12.5"/>
    </fixed>
    <fixed name="bend_19" stiffness="0.25" damping="0.025" armature="0.0025" springlength="0">
      <joint joint="joint_19" coef="-12.5"/>
      <joint joint="joint_20" coef="12.5"/>
    </fixed>
    <fixed name="bend_20" stiffness="0.25" damping="0.025" armature="0.0025" springlength="0">
      <joint joint="joint_20" coef="-12.5"/>
      <joint joint="joint_21" coef="12.5"/>
    </fixed>
    <fixed name="bend_21" stiffness="0.25" damping="0.025" armature="0.0025" springlength="0">
      <joint joint="joint_21" coef="-12.5"/>
      <joint joint="joint_22" coef="12.5"/>
    </fixed>
    <fixed name="bend_22" stiffness="0.25" damping="0.025" armature="0.0025" springlength="0">
      <joint joint="joint_22" coef="-12.5"/>
      <joint joint="joint_23" coef="12.5"/>
    </fixed>
    <fixed name="bend_23" stiffness="0.25" damping="0.025" armature="0.0025" springlength="0">
      <joint joint="joint_23" coef="-12.5"/>
      <joint joint="joint_24" coef="12.5"/>
    </fixed>
    <fixed name="bend_24" stiffness="0.25" damping="0.025" armature="0.0025" springlength="0">
      <joint joint="joint_24" coef="-12.5"/>
      <joint joint="joint_25" coef="12.5"/>
    </fixed>
    <fixed name="bend_25" stiffness="0.25" damping="0.025" armature="0.0025" springlength="0">
      <joint joint="joint_25" coef="-12.5"/>
      <joint joint="joint_26" coef="12.5"/>
    </fixed>
    <fixed name="bend_26" stiffness="0.25" damping="0.025" armature="0.0025" springlength="0">
      <joint joint="joint_26" coef="-12.5"/>
      <joint joint="joint_27" coef="12.5"/>
    </fixed>
    <fixed name="bend_27" stiffness="0.25" damping="0.025" armature="0.0025" springlength="0">
      <joint joint="joint_27" coef="-12.5"/>
      <joint joint="joint_28" coef="12.5"/>
    </fixed>
    <fixed name="bend_28" stiffness="0.25" damping="0.025" armature="0.0025" springlength="0">
      <joint joint="joint_28" coef="-12.5"/>
      <joint joint="joint_29" coef="12.5"/>
    </fixed>
    <fixed name="bend_29" stiffness="0.25" damping="0.025" armature="0.0025" springlength="0">
      <joint joint="joint_29" coef="-12.5"/>
      <joint joint="joint_30" coef="12.5"/>
    </fixed>
    <fixed name="bend_30" stiffness="0.25" damping="0.025" armature="0.0025" springlength="0">
      <joint joint="joint_30" coef="-12.5"/>
      <joint joint="joint_31" coef="12.5"/>
    </fixed>
    <fixed name="bend_31" stiffness="0.25" damping="0.025" armature="0.0025" springlength="0">
      <joint joint="joint_31" coef="-12.5"/>
      <joint joint="joint_32" coef="12.5"/>
    </fixed>
    <fixed name="bend_32" stiffness="0.25" damping="0.025" armature="0.0025" springlength="0">
      <joint joint="joint_32" coef="-12.5"/>
      <joint joint="joint_33" coef="12.5"/>
    </fixed>
    <fixed name="bend_33" stiffness="0.25" damping="0.025" armature="0.0025" springlength="0">
      <joint joint="joint_33" coef="-12.5"/>
      <joint joint="joint_34" coef="12.5"/>
    </fixed>
    <fixed name="bend_34" stiffness="0.25" damping="0.025" armature="0.0025" springlength="0">
      <joint joint="joint_34" coef="-12.5"/>
      <joint joint="joint_35" coef="12.5"/>
    </fixed>
    <fixed name="bend_35" stiffness="0.25" damping="0.025" armature="0.0025" springlength="0">
      <joint joint="joint_35" coef="-12.5"/>
      <joint joint="joint_36" coef="12.5"/>
    </fixed>
    <fixed name="bend_36" stiffness="0.25" damping="0.025" armature="0.0025" springlength="0">
      <joint joint="joint_36" coef="-12.5"/>
      <joint joint="joint_37" coef="16.6667"/>
    </fixed>
    <fixed name="bend_37" springlength="0">
      <joint joint="joint_37" coef="0"/>
      <joint joint="joint_38" coef="0"/>
    </fixed>
    <fixed name="bend_38" springlength="0">
      <joint joint="joint_38" coef="0"/>
      <joint joint="joint_39" coef="0"/>
    </fixed>
    <fixed name="bend_39" springlength="0">
      <joint joint="joint_39" coef="0"/>
      <joint joint="joint_40" coef="0"/>
    </fixed>
    <fixed name="bend_40" springlength="0">
      <joint joint="joint_40" coef="0"/>
      <joint joint="joint_41" coef="0"/>
    </fixed>
    <fixed name="bend_41" springlength="0">
      <joint joint="joint_41" coef="0"/>
      <joint joint="joint_42" coef="0"/>
    </fixed>
    <fixed name="bend_42" springlength="0">
      <joint joint="joint_42" coef="0"/>
      <joint joint="joint_43" coef="0"/>
    </fixed>
    <fixed name="bend_43" springlength="0">
      <joint joint="joint_43" coef="0"/>
      <joint joint="joint_44" coef="0"/>
    </fixed>
    <fixed name="bend_44" springlength="0">
      <joint joint="joint_44" coef="0"/>
      <joint joint="joint_45" coef="0"/>
    </fixed>
    <fixed name="bend_45" springlength="0">
      <joint joint="joint_45" coef="0"/>
      <joint joint="joint_46" coef="0"/>
    </fixed>
    <fixed name="bend_46" springlength="0">
      <joint joint="joint_46" coef="0"/>
      <joint joint="joint_47" coef="0"/>
    </fixed>
    <fixed name="bend_47" springlength="0">
      <joint joint="joint_47" coef="0"/>
      <joint joint="joint_48" coef="0"/>
    </fixed>
    <fixed name="bend_48" springlength="0">
      <joint joint="joint_48" coef="0"/>
      <joint joint="joint_49" coef="0"/>
    </fixed>
    <fixed name="bend_49" springlength="0">
      <joint joint="joint_49" coef="0"/>
      <joint joint="joint_50" coef="0"/>
    </fixed>
    <fixed name="bend_50" springlength="0">
      <joint joint="joint_50" coef="0"/>
      <joint joint="joint_51" coef="0"/>
    </fixed>
    <fixed name="bend_51" springlength="0">
      <joint joint="joint_51" coef="0"/>
      <joint joint="joint_52" coef="0"/>
    </fixed>
    <fixed name="bend_52" springlength="0">
      <joint joint="joint_52" coef="0"/>
      <joint joint="joint_53" coef="0"/>
    </fixed>
    <fixed name="bend_53" springlength="0">
      <joint joint="joint_53" coef="0"/>
      <joint joint="joint_54" coef="0"/>
    </fixed>
    <fixed name="bend_54" springlength="0">
      <joint joint="joint_54" coef="0"/>
      <joint joint="joint_55" coef="0"/>
    </fixed>
    <fixed name="bend_55" springlength="0">
      <joint joint="joint_55" coef="0"/>
      <joint joint="joint_56" coef="0"/>
    </fixed>
    <fixed name="bend_56" springlength="0">
      <joint joint="joint_56" coef="0"/>
      <joint joint="joint_57" coef="0"/>
    </fixed>
    <fixed name="bend_57" springlength="0">
      <joint joint="joint_57" coef="0"/>
      <joint joint="joint_58" coef="0"/>
    </fixed>
    <fixed name="bend_58" springlength="0">
      <joint joint="joint_58" coef="0"/>
      <joint joint="joint_59" coef="0"/>
    </fixed>
    <fixed name="bend_59" springlength="0">
      <joint joint="joint_59" coef="0"/>
      <joint joint="joint_60" coef="0"/>
    </fixed>
    <fixed name="bend_60" springlength="0">
      <joint joint="joint_60" coef="0"/>
      <joint joint="joint_61" coef="0"/>
    </fixed>
    <fixed name="bend_61" springlength="0">
      <joint joint="joint_61" coef="0"/>
      <joint joint="joint_62" coef="0"/>
    </fixed>
  </tendon>

  <keyframe>
    <key name="current" qpos="0.0199999 0.0399998 0.0399998 0.0399998 0.0399998 0.0399998 0.0399998 0.0399998 0.0399998 0.0399998 0.0399998 0.0399999 0.0399999 0.0399999 0.0399999 0.0399999 0.0399999 0.0399999 0.0399999 0.0399999 0.0399999 0.0399999 0.0399999 0.0399999 0.0399999 0.0399999 0.0399999 0.0399999 0.0399999 0.04 0.04 0.04 0.04 0.04 0.04 0.04 0.04 0.03 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0"/>
  </keyframe>
</mujoco>
