"""Shared fixtures of the Python suite (run by CTest: tests/CMakeLists.txt
sets PYTHONPATH to build/python and NDE5D_CLI to the command)."""

import os
import pathlib
import subprocess

import numpy as np
import pytest
import yaml

ROOT = pathlib.Path(__file__).resolve().parents[2]
EXAMPLES = ROOT / "examples"


@pytest.fixture
def cli():
    """Runs the nde5d command; returns (exit code, stderr)."""
    exe = os.environ.get("NDE5D_CLI", str(ROOT / "build" / "nde5d"))

    def run(*args, cwd=None):
        p = subprocess.run([exe, *map(str, args)], capture_output=True, text=True, cwd=cwd)
        return p.returncode, p.stderr

    return run


def load_job(name):
    """An example's job file as the dict a Python user would write."""
    with open(EXAMPLES / name / "job.yaml", encoding="utf-8") as f:
        return yaml.safe_load(f)


def sheet(seed, n=24):
    """A seeded curved sheet (vertices, triangles): size, curvature and
    tilt vary, so defaults are tested on shapes nobody tuned for."""
    rng = np.random.default_rng(seed)
    sx, sy = rng.uniform(0.2, 0.6, 2)
    amp = rng.uniform(0.0, 0.04)
    x, y = np.meshgrid(np.linspace(-sx / 2, sx / 2, n), np.linspace(-sy / 2, sy / 2, n))
    z = amp * np.sin(2 * np.pi * x / sx + rng.uniform(0, np.pi)) * np.cos(np.pi * y / sy)
    vertices = np.column_stack([x.ravel(), y.ravel(), z.ravel()])
    i, j = np.meshgrid(np.arange(n - 1), np.arange(n - 1))
    a = (j * n + i).ravel()
    triangles = np.concatenate([np.column_stack([a, a + 1, a + n + 1]),
                                np.column_stack([a, a + n + 1, a + n])])
    return vertices, triangles, (sx, sy)


def top_down(size, step="5 mm"):
    """One approach from above over a footprint of `size` (m)."""
    return {"approaches": [{"origin": [0, 0, 0.5], "look_at": [0, 0, 0], "up": [0, 1, 0],
                            "size": [0.9 * size[0], 0.9 * size[1]], "step": [step, step]}]}
