"""Ray executor: same records as the local executor for the same suite (local Ray instance)."""

from __future__ import annotations

import pytest
from test_bench import QUICK, comparable, write_suite

from hybridvs.bench import load_suite, run_suite

ray = pytest.importorskip("ray", reason="ray is not installed (pip install 'hybridvs[ray]')")


def test_ray_executor_matches_local(tmp_path) -> None:
    text = QUICK.replace("n = 6,", "n = 4,")
    suite = load_suite(write_suite(tmp_path, text))
    local = run_suite(suite, tmp_path / "local", executor="local", jobs=2, log=None)
    remote = run_suite(suite, tmp_path / "ray", executor="ray", jobs=2, log=None)
    assert len(remote.ran) == len(local.ran) > 0
    assert comparable(remote.records) == comparable(local.records)
    assert not ray.is_initialized()  # the executor shut down the instance it started
