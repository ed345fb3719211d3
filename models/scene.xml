<!-- The static environment of the hybridvs UR5 testbed. World frame = the robot's base_link
     (z up, the arm reaches along +x at q = 0); the robot stands on a pedestal, the target lies
     on the table in front of it. hybridvs/sim/scene.py attaches the UR5 (from the installed
     example-robot-data URDF) at the "robot_base" frame, the camera mount to its flange and the
     target (models/target.xml) at mujoco.target_in_world. Everything that is not a marker is
     grey or of low colour saturation, so that only the markers pass the detector's threshold. -->
<mujoco model="hybridvs_ur5">
  <compiler angle="radian"/>
  <!-- Contacts are off: the servo task is free-space motion, and the planner of a real cell
       would keep the arm off the table. -->
  <option timestep="0.002" integrator="implicitfast">
    <flag contact="disable"/>
  </option>
  <visual>
    <quality shadowsize="0" offsamples="0"/>
    <headlight ambient="0.35 0.35 0.35" diffuse="0.45 0.45 0.45" specular="0 0 0"/>
    <map znear="0.01" zfar="50"/>
  </visual>
  <asset>
    <material name="floor" rgba="0.42 0.42 0.44 1" specular="0" reflectance="0"/>
    <material name="table" rgba="0.55 0.52 0.48 1" specular="0.05" reflectance="0"/>
    <material name="pedestal" rgba="0.3 0.3 0.32 1" specular="0.1" reflectance="0"/>
  </asset>
  <worldbody>
    <light name="key" pos="0.6 -0.4 2.0" dir="-0.2 0.2 -1" directional="true" castshadow="false"
           diffuse="0.5 0.5 0.5" specular="0 0 0"/>
    <light name="fill" pos="-0.5 0.8 1.5" dir="0.4 -0.4 -1" directional="true" castshadow="false"
           diffuse="0.25 0.25 0.25" specular="0 0 0"/>
    <!-- Group 3: scenery the wrist camera does not see in the servo tasks (hidden from its
         render unless mujoco.render.full_scene; each geom costs ~0.1-0.5 ms on llvmpipe). -->
    <geom name="floor" type="plane" pos="0 0 -0.75" size="3 3 0.5" material="floor" group="3"/>
    <geom name="pedestal" type="cylinder" pos="0 0 -0.375" size="0.09 0.375" material="pedestal"
          group="3"/>
    <!-- Table top at z = -0.29 m: the default target (mujoco.target_in_world, z = -0.2 m with its
         board 8 cm behind the marker plane) rests on it. -->
    <geom name="table_top" type="box" pos="0.6 0.1 -0.31" size="0.6 0.8 0.02" material="table"/>
    <geom name="table_leg" type="box" pos="0.6 0.1 -0.54" size="0.05 0.05 0.21" material="table"
          group="3"/>
    <frame name="robot_base" pos="0 0 0"/>
  </worldbody>
</mujoco>
