"""Shared test set-up: headless rendering, no telemetry, repo-relative paths."""

import os
import sys
from pathlib import Path

os.environ.setdefault("MUJOCO_GL", "egl")
# rerun 0.41's analytics are off whenever CI is set (see hybridvs/viz/rerun_log.py).
os.environ.setdefault("CI", "1")
os.environ.pop("FORCE_RERUN_ANALYTICS", None)

ROOT = Path(__file__).resolve().parent.parent
os.chdir(ROOT)
sys.path.insert(0, str(Path(__file__).resolve().parent))
