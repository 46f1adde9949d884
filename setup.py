"""Builds qbal._core with the project's CMake for `pip install --no-build-isolation .` (pyproject.toml).

CMake configures a private build directory (build/pip) for this interpreter with only the library
and the extension (no tests, no benchmarks), builds the target qbal_python, and the extension file
is copied where setuptools packs it. QBAL_CMAKE_ARGS (environment) adds CMake arguments, e.g.
"-DCMAKE_CXX_COMPILER_LAUNCHER=ccache".
"""
import os
import pathlib
import shlex
import subprocess
import sys

from setuptools import Extension, setup
from setuptools.command.build_ext import build_ext

ROOT = pathlib.Path(__file__).resolve().parent


class CMakeExtension(Extension):
    def __init__(self, name):
        super().__init__(name, sources=[])


class CMakeBuild(build_ext):
    def build_extension(self, ext):
        build_dir = ROOT / "build" / "pip"
        configure = ["cmake", "-S", str(ROOT), "-B", str(build_dir), "-DCMAKE_BUILD_TYPE=Release",
                     "-DQBAL_BUILD_TESTS=OFF", "-DQBAL_BUILD_BENCH=OFF", "-DQBAL_BUILD_PYTHON=ON",
                     f"-DPython_EXECUTABLE={sys.executable}", *shlex.split(os.environ.get("QBAL_CMAKE_ARGS", ""))]
        if subprocess.run(["which", "ninja"], capture_output=True).returncode == 0:
            configure += ["-G", "Ninja"]
        subprocess.run(configure, check=True)
        subprocess.run(["cmake", "--build", str(build_dir), "--target", "qbal_python"], check=True)
        built = build_dir / "python" / "qbal" / pathlib.Path(self.get_ext_filename(ext.name)).name
        target = pathlib.Path(self.get_ext_fullpath(ext.name))
        target.parent.mkdir(parents=True, exist_ok=True)
        self.copy_file(str(built), str(target))


setup(ext_modules=[CMakeExtension("qbal._core")], cmdclass={"build_ext": CMakeBuild})
