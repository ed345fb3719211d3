<!-- Wrist camera: attached by hybridvs/sim/scene.py at the UR5 flange tool0. The "camera_cv"
     body is placed at the hand-eye transform e_T_c and its frame is the OpenCV camera frame
     (x right, y down, z along the optical axis); the MuJoCo camera inside it is rotated by pi
     about x (MuJoCo cameras look along -z with +y up), the only place this conversion is made.
     The housing lies behind the optical centre so that it never enters the view. -->
<mujoco model="camera_mount">
  <asset>
    <material name="mount" rgba="0.18 0.18 0.2 1" specular="0.2" reflectance="0"/>
  </asset>
  <worldbody>
    <body name="camera_mount">
      <geom name="flange_plate" type="cylinder" size="0.032 0.004" pos="0 0 0.004"
            material="mount" group="2"/>
      <body name="camera_cv">
        <geom name="camera_housing" type="box" size="0.03 0.02 0.02" pos="0 0 -0.024"
              material="mount" group="2"/>
        <site name="camera_cv" size="0.002" rgba="0 0 0 0"/>
        <camera name="wrist_camera" quat="0 1 0 0" mode="fixed"/>
      </body>
    </body>
  </worldbody>
</mujoco>
