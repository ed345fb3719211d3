<!-- The servo target: a matte board carrying the marker spheres on posts. The body frame is the
     target frame "o" of the scenario (markers at target.points_m). hybridvs/sim/scene.py adds
     one emissive sphere per point (distinct saturated colours) and its post, and sizes the board
     to lie behind all points (at z beyond the largest marker z; the camera looks along +z). -->
<mujoco model="target">
  <asset>
    <material name="board" rgba="0.88 0.88 0.86 1" specular="0" shininess="0" reflectance="0"/>
    <material name="post" rgba="0.55 0.55 0.55 1" specular="0" reflectance="0"/>
  </asset>
  <worldbody>
    <body name="target">
      <geom name="board" type="box" size="0.15 0.15 0.004" material="board"/>
      <site name="target_frame" size="0.002" rgba="0 0 0 0"/>
    </body>
  </worldbody>
</mujoco>
