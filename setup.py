"""Builds the nde5d Python package for pip (docs/python.md).

The extension is the CMake target nde5d_python, built in the checkout's
CMake build folder (build/, or $NDE5D_BUILD_DIR) by Debian's toolchain
against Debian's libraries: nothing is downloaded. A folder scripts/build
already built is reused, so installing costs a link at most.
"""

import os
import shutil
import subprocess
import sys

from setuptools import Extension, setup
from setuptools.command.build_ext import build_ext

ROOT = os.path.dirname(os.path.abspath(__file__))
os.makedirs(os.path.join(ROOT, "build", "setuptools"), exist_ok=True)


class CMakeBuild(build_ext):
    def build_extension(self, ext):
        build = os.environ.get("NDE5D_BUILD_DIR", os.path.join(ROOT, "build"))
        # The interpreter the extension is for; a venv's base one is the same
        # ABI and keeps the build folder's configuration as it is.
        python = os.path.realpath(getattr(sys, "_base_executable", sys.executable))
        if not os.path.exists(os.path.join(build, "CMakeCache.txt")):
            subprocess.check_call(["cmake", "-S", ROOT, "-B", build, "-G", "Ninja",
                                   "-DCMAKE_BUILD_TYPE=Release", f"-DPython_EXECUTABLE={python}"])
        subprocess.check_call(["cmake", "--build", build, "--target", "nde5d_python",
                               "--parallel", str(os.cpu_count() or 2)])
        built = os.path.join(build, "python", "nde5d")
        target = self.get_ext_fullpath(ext.name)
        os.makedirs(os.path.dirname(target), exist_ok=True)
        for name in os.listdir(built):
            if name.startswith("_nde5d.") and name.endswith(".so"):
                shutil.copyfile(os.path.join(built, name), target)
                return
        raise RuntimeError(f"{built}: the CMake build made no _nde5d extension")


setup(
    packages=["nde5d"],
    package_dir={"nde5d": "python/nde5d"},
    package_data={"nde5d": ["__init__.pyi", "py.typed"]},
    ext_modules=[Extension("nde5d._nde5d", sources=[])],
    cmdclass={"build_ext": CMakeBuild},
    options={"build": {"build_base": os.path.join("build", "setuptools")},
             "egg_info": {"egg_base": os.path.join("build", "setuptools")}},
)
