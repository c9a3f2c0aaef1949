#!/usr/bin/env python3
"""`pip install .` into fresh venvs, then Vantage used from outside the source tree (CTest label pip).

1. Debian's /usr/bin/python3: a venv with --system-site-packages (for numpy),
   `pip install --no-build-isolation --no-index .`, then a small plan from a folder outside the
   source tree, with the data found inside the installed package.
2. Another interpreter on this machine with headers (VANTAGE_PIP_SECOND_PYTHON, or pyenv's 3.10,
   Humble's Python): the same install (setuptools and wheel from Debian's python3-*-whl wheels
   when the venv lacks them); it has no numpy, so it checks what works without: the import,
   Config, Robot.load, data_dir(), and that an array call says numpy is missing. Skipped, and
   said so, when there is no such interpreter.

Usage: check_pip_install.py SOURCE_DIR. The venvs live in a temporary folder outside the source
tree, removed at the end. Prints the seconds of each install.
"""

import glob
import os
import pathlib
import shutil
import subprocess
import sys
import tempfile
import time

CHECK_FULL = r"""
import os, sys, pathlib
import numpy as np
import vantage, vantage.ros
from types import SimpleNamespace as NS
site = pathlib.Path(sys.argv[1]).resolve()
src = pathlib.Path(sys.argv[2]).resolve()
pkg = pathlib.Path(vantage.__file__).resolve().parent
assert pkg.parent == site, (pkg, site)
data = pathlib.Path(vantage.data_dir()).resolve()
assert data == pkg / "share" / "vantage" / "data", data
assert src not in data.parents and src not in pkg.parents
assert (data / "robots" / "free_flyer.urdf").is_file()
cfg = vantage.Config()
cfg.set("robot.urdf", "free_flyer")
cfg.set("planner.adaptive", False).set("planner.vertices", 300).set("utility.min_overlap", 0.0)
planner = vantage.Planner(cfg)
state = planner.robot.initial_state
scan = vantage.Simulator(cfg).scan(planner.robot, state)
planner.integrate(scan.points, scan.origin)
result = planner.plan(state, seed=1)
assert result.success, result.status
assert result.path[0].tolist() == state.tolist() and result.path[-1].tolist() == result.state.tolist()
f = [NS(name=n, offset=4 * i, datatype=7, count=1) for i, n in enumerate("xyz")]
msg = NS(height=1, width=1, fields=f, is_bigendian=False, point_step=12, row_step=12,
         data=np.array([1.0, 2.0, 3.0], "<f4").tobytes(), is_dense=True)
assert vantage.ros.point_cloud2_to_array(msg).tolist() == [[1.0, 2.0, 3.0]]
print("ok", sys.version.split()[0], vantage.__version__, result.status, len(result.path), "waypoints")
"""

CHECK_NO_NUMPY = r"""
import sys, pathlib
try:
    import numpy
    sys.exit("this check expects an interpreter without numpy")
except ImportError:
    pass
import vantage
site = pathlib.Path(sys.argv[1]).resolve()
pkg = pathlib.Path(vantage.__file__).resolve().parent
assert pkg.parent == site, (pkg, site)
data = pathlib.Path(vantage.data_dir()).resolve()
assert data == pkg / "share" / "vantage" / "data", data
cfg = vantage.Config()
cfg.set("robot.urdf", "free_flyer")
assert cfg.get("robot.urdf") == "free_flyer"
robot = vantage.Robot.load("free_flyer")
assert (robot.name, robot.dof, robot.joint_names) == ("free_flyer", 6, ["x", "y", "z", "yaw", "pitch", "roll"])
try:
    robot.initial_state
    sys.exit("an array came back without numpy")
except ImportError as e:
    assert "numpy" in str(e), e
try:
    vantage.Config().set("robot.no_such_key", 3)
    sys.exit("an unknown key was accepted")
except vantage.Error as e:
    assert "unknown key 'robot.no_such_key'" in str(e), e
print("ok", sys.version.split()[0], vantage.__version__, "without numpy")
"""


def run(cmd, **kw):
    print("+", " ".join(str(c) for c in cmd), flush=True)
    subprocess.run([str(c) for c in cmd], check=True, **kw)


def clean_env():
    env = {k: v for k, v in os.environ.items() if k not in ("PYTHONPATH", "VANTAGE_DATA_DIR", "PYTHONHOME")}
    env.setdefault("PIP_DISABLE_PIP_VERSION_CHECK", "1")
    return env


def install(python, venv, source, system_site, env):
    if venv.exists():
        shutil.rmtree(venv)
    run([python, "-m", "venv"] + (["--system-site-packages"] if system_site else []) + [venv])
    vpy = venv / "bin" / "python"
    # The build backend (setuptools, wheel) from Debian's wheels when the venv has none.
    for module, pattern in (("setuptools", "setuptools-*.whl"), ("wheel", "wheel-*.whl")):
        if subprocess.run([vpy, "-c", f"import {module}"], capture_output=True).returncode != 0:
            wheels = sorted(glob.glob(f"/usr/share/python-wheels/{pattern}"))
            if not wheels:
                return None, f"no {module} for {python} (Debian's python3-{module}-whl gives one)"
            run([vpy, "-m", "pip", "install", "-q", "--no-index", wheels[-1]], env=env)
    start = time.monotonic()
    run([vpy, "-m", "pip", "install", "-q", "--no-build-isolation", "--no-index", "--no-cache-dir"]
        + ([] if system_site else ["--no-deps"]) + [source], env=env, cwd=source)
    seconds = time.monotonic() - start
    site = subprocess.run([vpy, "-c", "import sysconfig; print(sysconfig.get_paths()['purelib'])"],
                          capture_output=True, text=True, check=True, env=env).stdout.strip()
    return (vpy, site, seconds), None


def second_interpreter():
    given = os.environ.get("VANTAGE_PIP_SECOND_PYTHON")
    candidates = [given] if given else sorted(glob.glob("/root/.pyenv/versions/3.10*/bin/python3")) + [
        shutil.which(f"python3.{m}") for m in (10, 12, 13, 9)]
    own = sys.version_info[:2]
    for c in candidates:
        if not c or not os.access(c, os.X_OK):
            continue
        probe = subprocess.run(
            [c, "-c", "import sys, sysconfig, os; print(sys.version_info[0], sys.version_info[1], "
                      "os.path.isfile(os.path.join(sysconfig.get_paths()['include'], 'Python.h')))"],
            capture_output=True, text=True)
        if probe.returncode != 0:
            continue
        major, minor, headers = probe.stdout.split()
        if (int(major), int(minor)) != own and headers == "True" and (3, 9) <= (int(major), int(minor)) <= (3, 13):
            return c
    return None


def main():
    source = pathlib.Path(sys.argv[1]).resolve()
    with tempfile.TemporaryDirectory(prefix="vantage-pip-") as tmp:
        check(source, pathlib.Path(tmp))


def check(source, work):
    outside = work / "elsewhere"
    outside.mkdir(exist_ok=True)
    env = clean_env()

    (vpy, site, seconds), _ = install("/usr/bin/python3", work / "venv-debian", source, True, env)
    print(f"pip install (Debian's python3): {seconds:.1f} s", flush=True)
    run([vpy, "-c", CHECK_FULL, site, source], env=env, cwd=outside)

    other = second_interpreter()
    if other is None:
        print("SKIP second interpreter: none with headers besides Debian's python3 "
              "(set VANTAGE_PIP_SECOND_PYTHON)")
        return
    got, why = install(other, work / "venv-second", source, False, env)
    if got is None:
        print(f"SKIP second interpreter {other}: {why}")
        return
    vpy, site, seconds = got
    print(f"pip install ({other}): {seconds:.1f} s", flush=True)
    has_numpy = subprocess.run([vpy, "-c", "import numpy"], capture_output=True).returncode == 0
    run([vpy, "-c", CHECK_FULL if has_numpy else CHECK_NO_NUMPY, site, source], env=env, cwd=outside)


if __name__ == "__main__":
    main()
