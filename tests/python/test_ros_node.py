"""examples/ros2/vantage_node.py against stand-in ROS 2 modules (rclpy, tf2_ros, sensor_msgs,
trajectory_msgs, std_srvs, builtin_interfaces, geometry_msgs) injected in sys.modules: a
simulated scan goes in as a PointCloud2 in the optical frame with its tf, a joint state is
received, the next_view service is called, and the published JointTrajectory is checked against
the real planner's plan; save_map writes a map that loads back.

The node drives the real Planner (Planner.integrate_cloud, PlanResult.trajectory), through a
wrapper that records the clouds it hands over.
"""

import importlib.util
import math
import pathlib
import struct
import sys
import types
from types import SimpleNamespace as NS

import numpy as np
import pytest

import vantage

NODE = pathlib.Path(__file__).resolve().parents[2] / "examples" / "ros2" / "vantage_node.py"


# --- the stand-in ROS 2 -------------------------------------------------------------------------


def message(class_name, **defaults):
    """A message class: keyword construction, every field defaulted (as rclpy's classes are)."""

    def __init__(self, **kw):
        for k, v in defaults.items():
            setattr(self, k, v() if callable(v) else v)
        for k, v in kw.items():
            if k not in defaults:
                raise AttributeError(f"{class_name} has no field {k}")
            setattr(self, k, v)

    return type(class_name, (), {"__init__": __init__})


def stand_in_ros():
    mods = {}

    def module(name, **attrs):
        m = types.ModuleType(name)
        m.__dict__.update(attrs)
        mods[name] = m
        return m

    Time_msg = message("Time", sec=0, nanosec=0)
    Duration = message("Duration", sec=0, nanosec=0)
    Header = message("Header", stamp=Time_msg, frame_id="")
    module("builtin_interfaces")
    module("builtin_interfaces.msg", Time=Time_msg, Duration=Duration)
    module("std_msgs")
    module("std_msgs.msg", Header=Header)
    Vector3 = message("Vector3", x=0.0, y=0.0, z=0.0)
    Quaternion = message("Quaternion", x=0.0, y=0.0, z=0.0, w=1.0)
    Transform = message("Transform", translation=Vector3, rotation=Quaternion)
    TransformStamped = message("TransformStamped", header=Header, child_frame_id="", transform=Transform)
    module("geometry_msgs")
    module("geometry_msgs.msg", Vector3=Vector3, Quaternion=Quaternion, Transform=Transform,
           TransformStamped=TransformStamped)
    PointField = message("PointField", name="", offset=0, datatype=0, count=1)
    PointCloud2 = message("PointCloud2", header=Header, height=0, width=0, fields=list, is_bigendian=False,
                          point_step=0, row_step=0, data=bytes, is_dense=False)
    JointState = message("JointState", header=Header, name=list, position=list, velocity=list, effort=list)
    module("sensor_msgs")
    module("sensor_msgs.msg", PointField=PointField, PointCloud2=PointCloud2, JointState=JointState)
    JointTrajectoryPoint = message("JointTrajectoryPoint", positions=list, velocities=list, accelerations=list,
                                   effort=list, time_from_start=Duration)
    JointTrajectory = message("JointTrajectory", header=Header, joint_names=list, points=list)
    module("trajectory_msgs")
    module("trajectory_msgs.msg", JointTrajectory=JointTrajectory, JointTrajectoryPoint=JointTrajectoryPoint)
    Trigger = type("Trigger", (), {"Request": message("Trigger_Request"),
                                   "Response": message("Trigger_Response", success=False, message="")})
    module("std_srvs")
    module("std_srvs.srv", Trigger=Trigger)

    class Parameter:
        def __init__(self, name, type_=None, value=None):
            self.name, self.value = name, value

    class Logger:
        def __init__(self):
            self.lines = []

        def info(self, m):
            self.lines.append(("info", m))

        def warning(self, m):
            self.lines.append(("warning", m))

        def error(self, m):
            self.lines.append(("error", m))

    class Node:
        def __init__(self, name, parameter_overrides=()):
            self.name = name
            self.overrides = {p.name: p.value for p in parameter_overrides}
            self.subscriptions, self.publishers, self.services = {}, {}, {}
            self.logger = Logger()

        def declare_parameter(self, name, default):
            return Parameter(name, value=self.overrides.get(name, default))

        def create_subscription(self, msg_type, topic, callback, qos):
            self.subscriptions[topic] = (msg_type, callback)

        def create_publisher(self, msg_type, topic, qos):
            pub = NS(msg_type=msg_type, sent=[])
            pub.publish = pub.sent.append
            self.publishers[topic] = pub
            return pub

        def create_service(self, srv_type, name, callback):
            self.services[name] = (srv_type, callback)

        def get_logger(self):
            return self.logger

        def destroy_node(self):
            pass

    class Time:
        def __init__(self, seconds=0.0):
            self.seconds = seconds

        @classmethod
        def from_msg(cls, msg):
            return cls(msg.sec + 1e-9 * msg.nanosec)

    module("rclpy", init=lambda args=None: None, spin=lambda node: None, try_shutdown=lambda: None)
    module("rclpy.node", Node=Node)
    module("rclpy.time", Time=Time)
    module("rclpy.parameter", Parameter=Parameter)
    mods["rclpy"].node, mods["rclpy"].time, mods["rclpy"].parameter = (mods["rclpy.node"], mods["rclpy.time"],
                                                                      mods["rclpy.parameter"])

    class TransformException(Exception):
        pass

    class Buffer:
        """tf2_ros.Buffer: set_transform(t, authority) then lookup_transform(target, source, time)."""

        def __init__(self):
            self.transforms, self.lookups = {}, []

        def set_transform(self, t, authority):
            self.transforms[(t.header.frame_id, t.child_frame_id)] = t

        def lookup_transform(self, target, source, time):
            self.lookups.append((target, source, time.seconds))
            if (target, source) not in self.transforms:
                raise TransformException(f'"{source}" passed to lookupTransform argument target_frame does not exist')
            return self.transforms[(target, source)]

    module("tf2_ros", Buffer=Buffer, TransformListener=lambda buffer, node: NS(buffer=buffer),
           TransformException=TransformException)
    return mods


@pytest.fixture
def ros2(monkeypatch):
    mods = stand_in_ros()
    for name, m in mods.items():
        monkeypatch.setitem(sys.modules, name, m)
    spec = importlib.util.spec_from_file_location("vantage_node_under_test", NODE)
    node_module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(node_module)
    return NS(mods=mods, node=node_module)


# --- the planner the node drives, with a record of its cloud calls ----------------------------------


class RecordingPlanner:
    """The real Planner, recording what the node hands to integrate_cloud."""

    def __init__(self, planner):
        self.real, self.cloud_calls = planner, []

    def __getattr__(self, name):
        return getattr(self.real, name)

    def integrate_cloud(self, points, pose, frame="sensor", intrinsics=None):
        self.cloud_calls.append((np.array(points), np.array(pose), frame, intrinsics))
        return self.real.integrate_cloud(points, pose, frame=frame, intrinsics=intrinsics)


# --- the test -----------------------------------------------------------------------------------

# Vantage's sensor frame (x forward) to the optical frame (z forward, x right, y down).
SENSOR_TO_OPTICAL = np.array([[0.0, 0, 1], [-1, 0, 0], [0, -1, 0]])


def quaternion(r):
    """The unit quaternion (x, y, z, w) of a rotation matrix (w > 0 branch: fine for the test's poses)."""
    w = math.sqrt(max(0.0, 1 + r[0, 0] + r[1, 1] + r[2, 2])) / 2
    if w > 1e-3:
        return ((r[2, 1] - r[1, 2]) / (4 * w), (r[0, 2] - r[2, 0]) / (4 * w), (r[1, 0] - r[0, 1]) / (4 * w), w)
    x = math.sqrt(max(0.0, 1 + r[0, 0] - r[1, 1] - r[2, 2])) / 2
    return (x, (r[0, 1] + r[1, 0]) / (4 * x), (r[0, 2] + r[2, 0]) / (4 * x), (r[2, 1] - r[1, 2]) / (4 * x))


def config_file(tmp_path):
    cfg = vantage.Config()
    cfg.set("robot.urdf", "free_flyer")
    cfg.set("planner.adaptive", False).set("planner.vertices", 300)
    cfg.set("utility.min_overlap", 0.0)
    path = tmp_path / "vantage.yaml"
    path.write_text(cfg.to_yaml())
    return cfg, path


def test_node_cloud_joint_state_next_view_and_save_map(ros2, tmp_path):
    m = ros2.mods
    cfg, cfg_path = config_file(tmp_path)
    P = m["rclpy.parameter"].Parameter
    overrides = [P("config", value=str(cfg_path)), P("world_frame", value="odom"), P("cloud_topic", value="/cam/points"),
                 P("map_path", value=str(tmp_path / "map.ot")), P("seed", value=7)]
    planner = RecordingPlanner(vantage.Planner(vantage.Config.load(str(cfg_path))))
    node = ros2.node.VantageNode(planner=planner, parameter_overrides=overrides)
    assert set(node.subscriptions) == {"/cam/points", "joint_states"}
    assert set(node.services) == {"~/next_view", "~/save_map"}
    assert node.publishers["next_view/trajectory"].msg_type is m["trajectory_msgs.msg"].JointTrajectory
    Trigger = m["std_srvs.srv"].Trigger

    # Before any joint state, next_view says what it waits for.
    res = node.services["~/next_view"][1](Trigger.Request(), Trigger.Response())
    assert not res.success and res.message == "no joint state yet on 'joint_states'"

    # A simulated scan of the free flyer, as a camera driver would publish it: the optical frame,
    # float32 x y z + a padding float, one row, with two NaN points (no return).
    robot = vantage.Robot.load("free_flyer")
    state = robot.initial_state
    scan = vantage.Simulator(cfg).scan(robot, state)
    optical_pose = scan.pose.copy()
    optical_pose[:3, :3] = scan.pose[:3, :3] @ SENSOR_TO_OPTICAL
    world_points = scan.points
    optical_points = (world_points - optical_pose[:3, 3]) @ optical_pose[:3, :3]
    optical_points = np.vstack([optical_points[:2], [[np.nan] * 3] * 2, optical_points[2:]]).astype(np.float32)
    n = len(optical_points)
    data = b"".join(struct.pack("<ffff", *p, 0.0) for p in optical_points)
    PF = m["sensor_msgs.msg"].PointField
    header = m["std_msgs.msg"].Header(stamp=m["builtin_interfaces.msg"].Time(sec=12, nanosec=500_000_000),
                                      frame_id="camera_optical")
    cloud = m["sensor_msgs.msg"].PointCloud2(
        header=header, height=1, width=n, is_bigendian=False, point_step=16, row_step=16 * n, data=data,
        fields=[PF(name="x", offset=0, datatype=7), PF(name="y", offset=4, datatype=7),
                PF(name="z", offset=8, datatype=7)])

    # Without the tf the cloud is dropped, with a warning naming both frames.
    node.subscriptions["/cam/points"][1](cloud)
    assert node.clouds == 0
    assert "no tf from 'camera_optical' to 'odom'" in node.logger.lines[-1][1]

    q = quaternion(optical_pose[:3, :3])
    tf = m["geometry_msgs.msg"].TransformStamped(child_frame_id="camera_optical")
    tf.header.frame_id = "odom"
    tf.transform.translation.x, tf.transform.translation.y, tf.transform.translation.z = optical_pose[:3, 3]
    tf.transform.rotation.x, tf.transform.rotation.y, tf.transform.rotation.z, tf.transform.rotation.w = q
    node.tf_buffer.set_transform(tf, "test")
    before = node.planner.map.counts()
    node.subscriptions["/cam/points"][1](cloud)
    assert node.clouds == 1
    assert node.tf_buffer.lookups[-1] == ("odom", "camera_optical", 12.5)
    after = node.planner.map.counts()
    assert after["occupied"] > before["occupied"] == 0 and after["free"] > 0
    (points, pose, frame, intrinsics), = planner.cloud_calls
    assert frame == "optical" and intrinsics is None
    np.testing.assert_allclose(pose, optical_pose, atol=1e-12)
    assert points.shape == (n, 3) and np.isnan(points[2:4]).all()
    assert points[[0, 1, 4]].tolist() == optical_points[[0, 1, 4]].astype(np.float64).tolist()
    # The cloud's points land on the scan's, within float32 rounding.
    back = points[np.isfinite(points).all(axis=1)] @ pose[:3, :3].T + pose[:3, 3]
    np.testing.assert_allclose(back, world_points, atol=1e-5)

    # A joint state with an extra joint and the robot's joints shuffled.
    names = list(robot.joint_names)
    js = m["sensor_msgs.msg"].JointState(name=["gripper"] + names[::-1], position=[0.04] + list(state[::-1]))
    node.subscriptions["joint_states"][1](js)
    assert node.state.tolist() == state.tolist()

    res = node.services["~/next_view"][1](Trigger.Request(), Trigger.Response())
    assert res.success, res.message
    sent = node.publishers["next_view/trajectory"].sent
    assert len(sent) == 1
    traj = sent[0]
    assert isinstance(traj, m["trajectory_msgs.msg"].JointTrajectory)
    assert traj.joint_names == names
    # The same plan as the real planner's from the same map, state and seed (7: the first plan).
    expected = vantage.Planner(cfg)
    expected.map = node.planner.map
    plan = expected.plan(state, seed=7)
    waypoints = np.asarray(plan.trajectory.positions)
    assert plan.success and len(traj.points) == len(waypoints) >= 2
    assert [p.positions for p in traj.points] == waypoints.tolist()
    assert traj.points[0].positions == state.tolist() and traj.points[-1].positions == plan.state.tolist()
    times = [p.time_from_start.sec + 1e-9 * p.time_from_start.nanosec for p in traj.points]
    assert times[0] == 0 and all(b >= a for a, b in zip(times, times[1:])) and times[-1] > 0
    assert all(isinstance(p.time_from_start, m["builtin_interfaces.msg"].Duration) for p in traj.points)
    assert all(0 <= p.time_from_start.nanosec < 10**9 for p in traj.points)
    assert res.message.startswith(f"success: {len(plan.path)} waypoints, ")
    # The next call plans with seed 8.
    assert node.plans == 1

    res = node.services["~/save_map"][1](Trigger.Request(), Trigger.Response())
    assert res.success and res.message == f"wrote {tmp_path / 'map.ot'}"
    assert vantage.PartialModel.load(str(tmp_path / "map.ot"), cfg).counts() == after


def test_node_rejects_an_unknown_cloud_frame_type(ros2):
    P = ros2.mods["rclpy.parameter"].Parameter
    with pytest.raises(vantage.Error, match=r"^parameter cloud_frame_type: 'camera' is not optical, sensor or world"):
        ros2.node.VantageNode(planner=NS(robot=NS(joint_names=[], name="x")),
                              parameter_overrides=[P("cloud_frame_type", value="camera")])


def test_a_bad_cloud_is_logged_not_raised(ros2, tmp_path):
    m = ros2.mods
    calls = []
    planner = NS(robot=NS(joint_names=["a"], name="stand-in"), integrate_cloud=lambda *a, **k: calls.append(a))
    node = ros2.node.VantageNode(planner=planner)
    tf = m["geometry_msgs.msg"].TransformStamped(child_frame_id="cam")
    tf.header.frame_id = "world"
    node.tf_buffer.set_transform(tf, "test")
    cloud = m["sensor_msgs.msg"].PointCloud2(height=1, width=1, point_step=12, row_step=12, data=bytes(12),
                                             fields=[m["sensor_msgs.msg"].PointField(name="x", offset=0, datatype=7)])
    cloud.header.frame_id = "cam"
    node.subscriptions["points"][1](cloud)
    assert calls == [] and node.clouds == 0
    assert node.logger.lines[-1] == ("error", "cloud dropped: PointCloud2.fields: no field 'y' (the fields are 'x')")
