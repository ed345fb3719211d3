"""Estimation of 3D quantities (pose, depth) from image measurements."""
