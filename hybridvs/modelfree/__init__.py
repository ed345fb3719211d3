"""Model-free hybrid servoing: the 3D features come from the images, not from a target model.

The paper's Sec. III-B replaces the model-based pose ``cd_T_c`` by the relative poses ``c0_T_c``
(current camera w.r.t. the initial one) and ``c0_T_cd`` (desired w.r.t. initial):

* :mod:`~hybridvs.modelfree.twoview` estimates ``c0_T_cd`` once, from the initial and desired
  images (essential matrix, homography or pure rotation, with explicit degeneracy detection),
  the scale being fixed by one prior (the target's mean depth at the desired pose);
* :mod:`~hybridvs.modelfree.tracker` follows ``c0_T_c`` during the run (iterated EKF: odometry
  prediction, correction by the two-view geometry of the initial and current images);
* :mod:`~hybridvs.modelfree.triangulate` gives the point depths for the image Jacobian;
* :mod:`~hybridvs.modelfree.estimator` ties them together for the runner.
"""
