"""The documented example, run against the installed prefix (PYTHONPATH=<prefix>/lib/python3/dist-packages)."""
import os
import sys
import tempfile

import numpy as np

prefix = os.path.realpath(sys.argv[1])
import vantage  # noqa: E402

assert os.path.realpath(vantage.__file__).startswith(prefix), vantage.__file__
assert os.path.realpath(vantage.data_dir()).startswith(prefix), vantage.data_dir()

os.chdir(tempfile.mkdtemp())
cfg = vantage.Config()
cfg.set("planner.max_vertices", 8000)
robot = vantage.Robot.load("mobile_manipulator")
state = robot.initial_state
pose = robot.sensor_pose(state)
sim = vantage.Simulator(cfg)
scan = sim.scan(robot, state)
model = vantage.PartialModel(cfg)
model.integrate(scan.points, scan.origin)
model.save("map.ot"); model = vantage.PartialModel.load("map.ot", cfg)
result = vantage.plan(model, robot, state, cfg)
assert result.status == "success" and result.path.shape[1] == 8 and result.utility > 0
cfg.set("recon.max_scans", 3)
run = vantage.reconstruct(cfg, "runs/py", on_scan=lambda rec: print(rec["coverage"]))
assert run["scans"] == 3 and os.path.isfile("runs/py/run.json")
print("vantage", vantage.__version__, "imported from the prefix", prefix)
