"""Random initial poses: seeded, every point in view, angles spread over the requested range."""

import numpy as np

from hybridvs.camera import project
from hybridvs.config import load_scenario
from hybridvs.geometry import inv_pose, rotation_angle, transform_points
from hybridvs.tasks import random_initial_poses, random_scenarios

BASE = load_scenario("scenarios/paper_general.toml", ('backend="ideal"',))


def test_poses_are_seeded_and_in_view():
    a = random_initial_poses(BASE, 50, seed=3)
    b = random_initial_poses(BASE, 50, seed=3)
    np.testing.assert_array_equal(a, b)
    assert not np.array_equal(a, random_initial_poses(BASE, 50, seed=4))
    intr = BASE.camera.intrinsics()
    xy, Z = project(transform_points(a, BASE.target.array()))
    assert np.all(Z > 0) and np.all(intr.border_margin(intr.to_pixels(xy)) > 0)


def test_drawn_rotations_follow_the_range():
    """Orbiting the target keeps large rotations in view: the angles are not squeezed to the
    small values that a rotation about the camera centre plus rejection would leave."""
    cd = BASE.task.desired.matrix()
    for max_deg in (45.0, 120.0):
        T = random_initial_poses(BASE, 300, seed=1, max_rotation_deg=max_deg)
        angles = np.rad2deg(rotation_angle((cd @ inv_pose(T))[:, :3, :3]))
        assert angles.max() <= max_deg + 1e-9
        assert np.median(angles) > 0.35 * max_deg
        assert angles.max() > 0.9 * max_deg


def test_random_scenarios_differ_only_by_task_and_seed():
    sc = random_scenarios(BASE, 3, seed=10)
    assert [s.seed for s in sc] == [10, 11, 12]
    assert all(s.law == BASE.law and s.task.desired == BASE.task.desired for s in sc)
    assert len({s.task.initial for s in sc}) == 3
