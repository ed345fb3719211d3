"""Simulation backends: where the camera is, what it sees, how it moves."""
