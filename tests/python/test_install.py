"""`pip install --no-build-isolation .` into a virtual environment, from the
checkout, with Debian's build tools and no package index."""

import os
import subprocess
import sys

from conftest import EXAMPLES, ROOT


def test_pip_installs_the_package_without_an_index(tmp_path):
    venv = tmp_path / "venv"
    subprocess.run([os.path.realpath(sys.executable), "-m", "venv", "--system-site-packages",
                    venv], check=True)
    env = dict(os.environ)
    env.pop("PYTHONPATH", None)  # the installed package, not the build folder's
    subprocess.run([venv / "bin" / "pip", "install", "--no-build-isolation", "--no-index",
                    "--quiet", ROOT], check=True, env=env, cwd=tmp_path)
    script = ("import nde5d, sys; m = nde5d.read_mesh(sys.argv[1]); "
              "print(nde5d.__file__); print(len(m.triangles))")
    out = subprocess.run([venv / "bin" / "python", "-c", script,
                          EXAMPLES / "panel" / "panel.ply"], check=True, env=env,
                         cwd=tmp_path, capture_output=True, text=True).stdout.split()
    assert out[0].startswith(str(venv)) and int(out[1]) > 1000
    site = next((venv / "lib").glob("python3*/site-packages/nde5d"))
    assert (site / "__init__.pyi").exists() and (site / "py.typed").exists()
