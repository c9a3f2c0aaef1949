"""`pip install .`: the Python module vantage for the interpreter that runs pip (3.9 - 3.13).

The build runs CMake on this project with that interpreter (Python_EXECUTABLE) and builds only
the module's target, vantage_python, and the libraries it links (no CLI, tests, benchmarks or
fuzzers). The package is laid out as Vantage's install tree inside the package folder, so that
the libraries find their data as they do in a CMake install (src/core/paths.h):

    vantage/__init__.py, ros.py, ...      the pure-Python part (python/vantage)
    vantage/_vantage.<abi>.so             the extension (RPATH $ORIGIN/lib)
    vantage/lib/libvantage_<module>.so.X.Y
    vantage/share/vantage/data/           robots, objects (the libraries' ../share/vantage)

The CMake build folder is build-pip-<interpreter>/ beside build/: the same depth as build/, so
ccache (CCACHE_BASEDIR = this folder) reuses the objects `make build` compiled. pyproject.toml
declares the build requirements; docs/library.md says how to install.
"""

import glob
import os
import pathlib
import re
import shutil
import subprocess
import sys

from setuptools import Extension, setup
from setuptools.command.build_ext import build_ext

ROOT = pathlib.Path(__file__).resolve().parent


def cmake_version():
    text = (ROOT / "CMakeLists.txt").read_text()
    return re.search(r"project\(vantage VERSION ([0-9.]+)", text).group(1)


class CMakeBuild(build_ext):
    def build_extension(self, ext):
        tag = sys.implementation.cache_tag or f"py{sys.version_info[0]}{sys.version_info[1]}"
        build = pathlib.Path(os.environ.get("VANTAGE_PIP_BUILD_DIR", ROOT / f"build-pip-{tag}")).resolve()
        args = [
            "cmake", "-S", str(ROOT), "-B", str(build),
            "-DCMAKE_BUILD_TYPE=Release",
            f"-DPython_EXECUTABLE={sys.executable}",
            "-DVANTAGE_BUILD_PYTHON=ON", "-DVANTAGE_BUILD_TESTS=OFF", "-DVANTAGE_BUILD_BENCH=OFF",
            "-DVANTAGE_BUILD_FUZZ=OFF",
            # The package's own layout (see above), already in the build tree.
            "-DCMAKE_INSTALL_LIBDIR=vantage/lib", "-DCMAKE_INSTALL_DATADIR=vantage/share",
            "-DVANTAGE_PYTHON_INSTALL_DIR=.", "-DCMAKE_BUILD_WITH_INSTALL_RPATH=ON",
        ]
        if shutil.which("ninja") and not (build / "CMakeCache.txt").exists():
            args += ["-G", "Ninja"]
        try:  # pybind11 from the build environment (PyPI's), else the system's CMake package
            import pybind11

            args.append(f"-Dpybind11_DIR={pybind11.get_cmake_dir()}")
        except ImportError:
            pass
        env = dict(os.environ)
        env.setdefault("CCACHE_BASEDIR", str(ROOT))
        jobs = env.get("CMAKE_BUILD_PARALLEL_LEVEL", "2")
        subprocess.run(args, check=True, env=env)
        subprocess.run(["cmake", "--build", str(build), "-j", jobs, "--target", "vantage_python"], check=True, env=env)

        built = glob.glob(str(build / "python" / "vantage" / "_vantage*.so"))
        if len(built) != 1:
            raise RuntimeError(f"vantage: expected one built extension in {build}/python/vantage, found {built}")
        target = pathlib.Path(self.get_ext_fullpath(ext.name))
        package = target.parent
        package.mkdir(parents=True, exist_ok=True)
        shutil.copyfile(built[0], target)
        # The libraries under their SONAME (libvantage_core.so.0.1), the name the loader asks for.
        (package / "lib").mkdir(exist_ok=True)
        for lib in glob.glob(str(build / "vantage" / "lib" / "libvantage_*.so.*")):
            if re.fullmatch(r"libvantage_\w+\.so\.\d+\.\d+", os.path.basename(lib)):
                shutil.copyfile(lib, package / "lib" / os.path.basename(lib))
        data = package / "share" / "vantage" / "data"
        if data.exists():
            shutil.rmtree(data)
        shutil.copytree(ROOT / "data", data, ignore=shutil.ignore_patterns(".gitignore"))


setup(
    version=cmake_version(),
    packages=["vantage"],
    package_dir={"vantage": "python/vantage"},
    package_data={"vantage": ["py.typed", "*.pyi"]},
    ext_modules=[Extension("vantage._vantage", sources=[])],
    cmdclass={"build_ext": CMakeBuild},
    options={"build": {"build_base": "build-pip"}},
    zip_safe=False,
)
