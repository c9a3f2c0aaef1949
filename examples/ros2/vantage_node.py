#!/usr/bin/env python3
"""Vantage as a ROS 2 node (Humble, Jazzy): clouds and tf in, the next view out.

- subscribes to a ``sensor_msgs/PointCloud2`` topic (parameter ``cloud_topic``), looks up the tf
  from the cloud's ``header.frame_id`` to ``world_frame`` at the cloud's stamp, and integrates
  the cloud into the partial model with ``Planner.integrate_cloud(points, pose, frame=...)``
  (``cloud_frame_type``: ``optical``, as camera drivers publish; NaN pixels of an organized cloud
  become misses along their rays);
- subscribes to ``sensor_msgs/JointState`` (``joint_state_topic``) for the robot's current state;
- offers the service ``~/next_view`` (``std_srvs/Trigger``): plans the next best view from the
  current joint state, publishes the timed path as ``trajectory_msgs/JointTrajectory`` on
  ``trajectory_topic`` and answers success and a one-line summary;
- offers ``~/save_map`` (``std_srvs/Trigger``): writes the partial model to ``map_path`` (.ot).

Parameters: ``config`` (a Vantage YAML config; empty: the defaults), ``world_frame``,
``cloud_topic``, ``cloud_frame_type``, ``joint_state_topic``, ``trajectory_topic``, ``map_path``,
``seed`` (the n-th plan uses seed + n). docs/real-robot.md ("ROS 2") says how to run it.

All message handling is vantage.ros (tested without ROS in tests/python/test_ros.py); this file
is only the wiring, tested against stand-in ROS modules in tests/python/test_ros_node.py.
"""

import rclpy
import tf2_ros
from builtin_interfaces.msg import Duration
from rclpy.node import Node
from rclpy.time import Time
from sensor_msgs.msg import JointState, PointCloud2
from std_srvs.srv import Trigger
from trajectory_msgs.msg import JointTrajectory, JointTrajectoryPoint

import vantage
from vantage import ros as vros

PARAMETERS = {
    "config": "",
    "world_frame": "world",
    "cloud_topic": "points",
    "cloud_frame_type": "optical",
    "joint_state_topic": "joint_states",
    "trajectory_topic": "next_view/trajectory",
    "map_path": "vantage_map.ot",
    "seed": 1,
}


class VantageNode(Node):
    """The node. planner: a ready vantage.Planner (default: one built from the ``config``
    parameter); other keyword arguments go to rclpy's Node (e.g. parameter_overrides)."""

    def __init__(self, planner=None, **node_options):
        super().__init__("vantage", **node_options)
        p = {name: self.declare_parameter(name, default).value for name, default in PARAMETERS.items()}
        self.params = p
        if p["cloud_frame_type"] not in ("optical", "sensor", "world"):
            raise vantage.Error(f"parameter cloud_frame_type: '{p['cloud_frame_type']}' is not optical, sensor or world")
        if planner is None:
            cfg = vantage.Config.load(p["config"]) if p["config"] else vantage.Config()
            planner = vantage.Planner(cfg)
        self.planner = planner
        self.joint_names = list(planner.robot.joint_names)
        self.state = None
        self.clouds = 0
        self.plans = 0

        self.tf_buffer = tf2_ros.Buffer()
        self.tf_listener = tf2_ros.TransformListener(self.tf_buffer, self)
        self.create_subscription(PointCloud2, p["cloud_topic"], self.on_cloud, 1)
        self.create_subscription(JointState, p["joint_state_topic"], self.on_joint_state, 10)
        self.trajectory_pub = self.create_publisher(JointTrajectory, p["trajectory_topic"], 1)
        self.create_service(Trigger, "~/next_view", self.on_next_view)
        self.create_service(Trigger, "~/save_map", self.on_save_map)
        self.get_logger().info(
            f"vantage {vantage.__version__}: robot {planner.robot.name} ({len(self.joint_names)} joints), "
            f"clouds on '{p['cloud_topic']}' ({p['cloud_frame_type']} frame) into '{p['world_frame']}'"
        )

    def on_joint_state(self, msg):
        try:
            self.state = vros.joint_state_to_state(msg, self.joint_names)
        except vantage.Error as e:
            self.get_logger().warning(f"joint state ignored: {e}")

    def on_cloud(self, msg):
        world = self.params["world_frame"]
        try:
            tf = self.tf_buffer.lookup_transform(world, msg.header.frame_id, Time.from_msg(msg.header.stamp))
        except tf2_ros.TransformException as e:
            self.get_logger().warning(f"cloud dropped: no tf from '{msg.header.frame_id}' to '{world}' ({e})")
            return
        try:
            pose = vros.transform_to_matrix(tf)
            points = vros.point_cloud2_to_array(msg)
            self.planner.integrate_cloud(points, pose, frame=self.params["cloud_frame_type"])
        except vantage.Error as e:
            self.get_logger().error(f"cloud dropped: {e}")
            return
        self.clouds += 1

    def on_next_view(self, request, response):
        if self.state is None:
            response.success = False
            response.message = f"no joint state yet on '{self.params['joint_state_topic']}'"
            return response
        try:
            result = self.planner.plan(self.state, seed=int(self.params["seed"]) + self.plans)
            self.plans += 1
            if not result.success:
                response.success = False
                response.message = f"no next view: {result.status}"
                return response
            msg = vros.plan_to_joint_trajectory(result, JointTrajectory, JointTrajectoryPoint, Duration)
        except vantage.Error as e:
            response.success = False
            response.message = str(e)
            return response
        self.trajectory_pub.publish(msg)
        end = msg.points[-1].time_from_start
        response.success = True
        response.message = (
            f"{result.status}: {len(msg.points)} waypoints, {end.sec + end.nanosec * 1e-9:.3f} s, "
            f"utility {result.utility:.6g}, published on '{self.params['trajectory_topic']}'"
        )
        return response

    def on_save_map(self, request, response):
        try:
            self.planner.map.save(self.params["map_path"])
        except vantage.Error as e:
            response.success, response.message = False, str(e)
            return response
        response.success, response.message = True, f"wrote {self.params['map_path']}"
        return response


def main(args=None):
    rclpy.init(args=args)
    node = VantageNode()
    try:
        rclpy.spin(node)
    except KeyboardInterrupt:
        pass
    finally:
        node.destroy_node()
        rclpy.try_shutdown()


if __name__ == "__main__":
    main()
