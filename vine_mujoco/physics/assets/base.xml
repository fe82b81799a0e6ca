<!-- Hand-written base scene of vine_mujoco. vine_mujoco.mjcf adds the segment chain,
     its bending tendons, the tip and the obstacles with MjSpec, and sets the
     physical constants of the default classes from VineConfig / SimConfig. -->
<mujoco model="vine">
  <compiler angle="radian" autolimits="true"/>

  <!-- A vine on a table: no gravity. Quasi-static settling: Euler steps from rest in
       the metric M + h^2 K, where M + h^2 K is the mass matrix once every joint and bending
       tendon carries the armature h^2 x its stiffness (set by vine_mujoco.mjcf, with the
       contact solref and the refsafe flag, from the timestep): one step from rest is then
       a Newton step on the strain energy of paper Eq. 3. Keep the Newton solver: PGS
       diverges on this light, stiff chain. -->
  <option timestep="0.1" integrator="Euler" gravity="0 0 0" cone="pyramidal"/>

  <visual>
    <global offwidth="1280" offheight="960" azimuth="90" elevation="-90"/>
    <quality shadowsize="0"/>
    <headlight ambient="0.45 0.45 0.45" diffuse="0.55 0.55 0.55" specular="0.1 0.1 0.1"/>
    <map znear="0.01"/>
  </visual>

  <asset>
    <texture name="grid" type="2d" builtin="checker" rgb1="0.93 0.93 0.91" rgb2="0.86 0.86 0.84"
             width="512" height="512"/>
    <material name="grid" texture="grid" texrepeat="12 12"/>
    <material name="vine" rgba="0.85 0.22 0.15 1"/>
    <material name="obstacle" rgba="0.15 0.3 0.75 1" specular="0" shininess="0"/>
    <material name="base" rgba="0.25 0.25 0.25 1"/>
  </asset>

  <default>
    <!-- Segments: hinges about z at each segment start; capsules of radius r_r.
         Segments collide with obstacles only (contype 1 / conaffinity 2), frictionless
         (condim 1) like the paper's constraint. Stiffness, springref and the capsule
         size are per element: they derive from gamma1, gamma2 and each segment length. -->
    <default class="segment">
      <joint type="hinge" axis="0 0 1" damping="0" armature="1e-8"/>
      <geom type="capsule" material="vine" contype="1" conaffinity="2" condim="1"
            solimp="0.9999 0.9999 0.001 0.5 2" size="0.05 0.05"/>
    </default>
    <!-- Obstacles: a vertical capsule for contact (exact capsule-capsule collider; in the
         vine's plane it is the disc of radius r_o) and a cylinder to look at. -->
    <default class="obstacle">
      <geom type="capsule" contype="2" conaffinity="1" condim="1" group="3"
            solimp="0.9999 0.9999 0.001 0.5 2" rgba="0.2 0.4 0.85 0.3"/>
      <default class="obstacle_visual">
        <geom type="cylinder" contype="0" conaffinity="0" group="1" material="obstacle"/>
      </default>
    </default>
  </default>

  <worldbody>
    <light name="sun" pos="2 0 8" dir="0 0 -1" directional="true" diffuse="0.5 0.5 0.5"/>
    <geom name="floor" type="plane" pos="2 0 -0.3" size="7 7 0.1" material="grid"
          contype="0" conaffinity="0"/>
    <!-- Looks straight down on the workspace x in [-1, 5], y in [-4.5, 4.5]. -->
    <camera name="top" pos="2 0 11.5" xyaxes="1 0 0 0 1 0" fovy="45"/>
    <!-- The navigation goal (a mocap body the environments move); never collides. -->
    <body name="goal" mocap="true" pos="2 0 0">
      <geom name="goal" type="sphere" size="0.1" rgba="0.05 0.6 0.15 1" contype="0"
            conaffinity="0" group="2"/>
    </body>
    <body name="base">
      <geom name="base" type="box" pos="-0.1 0 0" size="0.1 0.15 0.08" material="base"
            contype="0" conaffinity="0"/>
    </body>
  </worldbody>
</mujoco>
