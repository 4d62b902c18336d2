"""Builds the Python package agglo through the project's CMake (pyproject.toml holds the metadata).

The extension agglo._core is the CMake target agglo_python, configured engine-only for the
interpreter that runs this script (sys.executable), so a venv's pip builds a module for the
venv's Python. The version is CMake's project version, read from CMakeLists.txt: one number for
the library, the command line and the Python package.

Environment: CMAKE_ARGS, extra arguments for the configure step (split like a shell would);
AGGLO_CMAKE_BUILD_DIR, a CMake build folder to configure and build in instead of
build-python/temp.*/cmake (a folder already built engine-only then builds only the module; its
cache keeps this interpreter as Python3_EXECUTABLE);
CMAKE_BUILD_PARALLEL_LEVEL, the build's jobs (default: every core).
"""

import os
import re
import shlex
import shutil
import subprocess
import sys
import sysconfig
from pathlib import Path

from setuptools import Extension, setup
from setuptools.command.build_ext import build_ext

ROOT = Path(__file__).resolve().parent


def project_version():
    text = (ROOT / "CMakeLists.txt").read_text()
    match = re.search(r"project\(agglo\s+VERSION\s+([0-9]+\.[0-9]+\.[0-9]+)", text)
    if not match:
        raise RuntimeError("CMakeLists.txt: no `project(agglo VERSION x.y.z ...)` to take the version from")
    return match.group(1)


class CMakeExtension(Extension):
    """An extension that CMake builds: no sources for setuptools to compile."""

    def __init__(self, name, target):
        super().__init__(name, sources=[])
        self.target = target


class CMakeBuild(build_ext):
    def build_extension(self, ext):
        if shutil.which("cmake") is None:
            raise RuntimeError("building agglo needs CMake 3.25 or later on PATH (Debian: apt-get install cmake)")
        build_dir = Path(os.environ.get("AGGLO_CMAKE_BUILD_DIR") or Path(self.build_temp) / "cmake").resolve()
        configure = [
            "cmake", "-S", str(ROOT), "-B", str(build_dir),
            "-DAGGLO_ENGINE_ONLY=ON", "-DAGGLO_BUILD_PYTHON=ON",
            "-DPython3_EXECUTABLE=" + sys.executable,
            "-DCMAKE_BUILD_TYPE=" + ("Debug" if self.debug else "Release"),
        ]
        # pip's isolated builds bring pybind11 as a Python package: point CMake at its config.
        try:
            import pybind11

            configure.append("-Dpybind11_DIR=" + pybind11.get_cmake_dir())
        except ImportError:
            pass  # Debian's pybind11-dev: CMake finds it by itself
        if not (build_dir / "CMakeCache.txt").exists() and shutil.which("ninja"):
            configure += ["-G", "Ninja"]
        configure += shlex.split(os.environ.get("CMAKE_ARGS", ""))
        subprocess.run(configure, check=True)
        jobs = os.environ.get("CMAKE_BUILD_PARALLEL_LEVEL") or str(os.cpu_count() or 1)
        subprocess.run(["cmake", "--build", str(build_dir), "--target", ext.target, "--parallel", jobs], check=True)

        # The module for this interpreter (a reused folder may hold one for another Python too).
        built = build_dir / "apps" / "python" / "agglo" / ("_core" + sysconfig.get_config_var("EXT_SUFFIX"))
        if not built.exists():
            raise RuntimeError("CMake built no {0}".format(built))
        destination = Path(self.get_ext_fullpath(ext.name))
        destination.parent.mkdir(parents=True, exist_ok=True)
        shutil.copyfile(built, destination)


# Not build/: that is where README's CMake build lives. egg_info needs its folder to exist.
(ROOT / "build-python").mkdir(exist_ok=True)
setup(
    version=project_version(),
    packages=["agglo"],
    package_dir={"agglo": "apps/python/agglo"},
    ext_modules=[CMakeExtension("agglo._core", target="agglo_python")],
    cmdclass={"build_ext": CMakeBuild},
    options={"build": {"build_base": "build-python"}, "egg_info": {"egg_base": "build-python"}},
    zip_safe=False,
)
