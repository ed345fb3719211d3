"""The robot arm: kinematics of the UR5 and its wrist camera (Pinocchio)."""
