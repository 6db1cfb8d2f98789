<!-- rsd's planar biped, authored from the body facts in BENCHMARKS.md (gym v3 Walker2d's
     dimensions): the hopper's torso and two copies of its leg, feet from x 0 to 0.2 (right foot
     friction 0.9, left 1.9), density 1000. Joints: rootx, rootz, rooty, then right thigh/leg/foot
     and left thigh/leg/foot. Timestep 0.002 with RK4; the environment applies frame skip 4. -->
<mujoco model="rsd-walker2d">
  <compiler angle="degree" coordinate="local" inertiafromgeom="true"/>
  <option integrator="RK4" timestep="0.002"/>
  <default>
    <joint type="hinge" axis="0 -1 0" limited="true" armature="0.01" damping="0.1"/>
    <geom type="capsule" contype="1" conaffinity="0" condim="3" density="1000" friction="0.7 0.1 0.1"
          rgba="0.8 0.6 0.4 1"/>
    <motor ctrllimited="true" ctrlrange="-1 1" gear="100"/>
  </default>
  <worldbody>
    <light pos="0 0 4" dir="0 0 -1" directional="true"/>
    <geom name="floor" type="plane" size="40 40 40" conaffinity="1" condim="3" rgba="0.8 0.9 0.8 1"/>
    <body name="torso" pos="0 0 1.25">
      <joint name="rootx" type="slide" axis="1 0 0" limited="false" armature="0" damping="0"/>
      <joint name="rootz" type="slide" axis="0 0 1" limited="false" armature="0" damping="0" ref="1.25"/>
      <joint name="rooty" type="hinge" axis="0 1 0" limited="false" armature="0" damping="0"/>
      <geom name="torso" fromto="0 0 0.2 0 0 -0.2" size="0.05" friction="0.9 0.1 0.1"/>
      <body name="thigh" pos="0 0 -0.2">
        <joint name="thigh" range="-150 0"/>
        <geom name="thigh" fromto="0 0 0 0 0 -0.45" size="0.05"/>
        <body name="leg" pos="0 0 -0.45">
          <joint name="leg" range="-150 0"/>
          <geom name="leg" fromto="0 0 0 0 0 -0.5" size="0.04"/>
          <body name="foot" pos="0 0 -0.5">
            <joint name="foot" range="-45 45"/>
            <geom name="foot" fromto="0 0 0 0.2 0 0" size="0.06" friction="0.9 0.1 0.1"/>
          </body>
        </body>
      </body>
      <body name="thigh_left" pos="0 0 -0.2">
        <joint name="thigh_left" range="-150 0"/>
        <geom name="thigh_left" fromto="0 0 0 0 0 -0.45" size="0.05" rgba="0.7 0.3 0.6 1"/>
        <body name="leg_left" pos="0 0 -0.45">
          <joint name="leg_left" range="-150 0"/>
          <geom name="leg_left" fromto="0 0 0 0 0 -0.5" size="0.04" rgba="0.7 0.3 0.6 1"/>
          <body name="foot_left" pos="0 0 -0.5">
            <joint name="foot_left" range="-45 45"/>
            <geom name="foot_left" fromto="0 0 0 0.2 0 0" size="0.06" friction="1.9 0.1 0.1"
                  rgba="0.7 0.3 0.6 1"/>
          </body>
        </body>
      </body>
    </body>
  </worldbody>
  <actuator>
    <motor joint="thigh"/>
    <motor joint="leg"/>
    <motor joint="foot"/>
    <motor joint="thigh_left"/>
    <motor joint="leg_left"/>
    <motor joint="foot_left"/>
  </actuator>
</mujoco>
