"""Shared fixtures of the nsr_bullet tests (run by ctest with PYTHONPATH=build/python and
NSR_BINARY=build/experiments/nsr; or by hand: PYTHONPATH=build/python python3 -m pytest
tests/python)."""

import os
import pathlib
import subprocess

import numpy as np
import pytest

ROOT = pathlib.Path(__file__).resolve().parents[2]

# Whether the build under test has rendering (CMake's NSR_WITH_RENDER, which ctest passes as
# NSR_WITH_RENDER=ON or OFF; ON when unset): FetchEnv.render() draws frames, or raises
# RuntimeError in a build configured with -DNSR_WITH_RENDER=OFF.
WITH_RENDER = os.environ.get("NSR_WITH_RENDER", "ON").upper() not in ("OFF", "0", "NO", "FALSE")
needs_rendering = pytest.mark.skipif(not WITH_RENDER, reason="built with -DNSR_WITH_RENDER=OFF")
without_rendering = pytest.mark.skipif(WITH_RENDER, reason="built with rendering")


@pytest.fixture(scope="session")
def nsr_binary():
    """The nsr program of the build under test."""
    path = pathlib.Path(os.environ.get("NSR_BINARY", ROOT / "build" / "experiments" / "nsr"))
    path = path.resolve()  # the fixtures run it from other folders
    if not path.exists():
        pytest.fail(f"{path} is not built (cmake --build build)")
    return path


def random_actions(count, seed, decimals=6):
    """Uniform random actions in [-1.2, 1.2]^4 (some clipped), rounded as an action file
    carries them."""
    rng = np.random.default_rng(seed)
    return np.round(rng.uniform(-1.2, 1.2, size=(count, 4)), decimals)


def write_action_file(path, actions):
    with open(path, "w") as out:
        out.write("# random actions (tests/python)\n")
        for a in actions:
            out.write(" ".join(f"{v:.6f}" for v in a) + "\n")


@pytest.fixture(scope="session")
def trained_run(tmp_path_factory, nsr_binary):
    """A short quickstart run (FetchReach, NSR, 10 cycles: about 6 s; its policy succeeds in
    most episodes)."""
    folder = tmp_path_factory.mktemp("quickstart")
    subprocess.run([str(nsr_binary), "train", str(ROOT / "experiments" / "quickstart.yaml"),
                    "epochs=1", "cycles_per_epoch=10", "video_every_epochs=0",
                    "evaluate_every_cycle_epochs=0", "--quiet"],
                   cwd=folder, check=True, capture_output=True)
    return folder / "runs" / "quickstart" / "seed0"
