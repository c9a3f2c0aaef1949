#pragma once
// Shared by the binding files: conversions between numpy arrays and Vantage's types, with the
// checks every entry point applies (shape, dtype, finite values), and the wrapped types.
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <chrono>
#include <memory>
#include <string>
#include <vector>

#include "vantage/core/config.h"
#include "vantage/core/sensor_cloud.h"
#include "vantage/core/types.h"
#include "vantage/map/partial_model.h"
#include "vantage/planning/planner.h"
#include "vantage/robot/robot_model.h"

namespace vantage::python {

namespace py = pybind11;

/// A robot as Python holds it: immutable, shared by the objects that use it.
struct PyRobot {
  std::shared_ptr<const robot::RobotModel> model;
};

/// Raises vantage.Error (a ValueError) with `message`.
[[noreturn]] void raise(const std::string& message);

/// A real-valued numpy view of `obj` (any array-like of integers or floats) as float64, C order.
/// Raises TypeError for other objects and dtypes (strings, complex, objects, booleans).
py::array_t<double, py::array::c_style> realArray(const py::handle& obj, const char* what);

/// A robot state: `obj` must hold exactly `dof` finite values (shape (dof,)).
std::vector<double> toState(const py::handle& obj, int dof, const char* what);
/// Points of shape (N, 3), finite, as float32 (the precision of Vantage's clouds).
PointCloud toPoints(const py::handle& obj, const char* what);
/// A point of shape (3,), finite.
Vec3 toVec3(const py::handle& obj, const char* what);

/// A rigid 4x4 transform (finite, a rotation and a translation, last row 0 0 0 1); raises
/// vantage.Error "`who`: pose must be ...".
Pose toRigidPose(const py::handle& obj, const std::string& who);

py::array_t<double> toNumpy(const std::vector<double>& v);
py::array_t<double> toNumpy(const Pose& pose);
py::array_t<double> toNumpy(const PointCloud& points);
/// A JSON text as Python objects (dict, list, ...), through the json module.
py::object fromJson(const std::string& text);

/// The PartialModel of `config` as Vantage's loop builds it: W_box from map.object_box, the table
/// of the scene section as the known occupied box.
map::PartialModel newModel(const Config& config);
py::dict countsDict(const map::PartialModel& model);
/// Per point a 0/1 flag (None: every point a hit); `hit` must be booleans or integers of shape (n,).
std::vector<std::uint8_t> toHitFlags(const py::handle& hit, std::size_t n, const char* what);
py::dict integrationDict(const map::IntegrationStats& stats);
/// PartialModel.integrate: points (N, 3), origin (3,), optional hit flags.
py::dict integratePoints(map::PartialModel& model, const py::handle& points, const py::handle& origin,
                         const py::handle& hit, const char* who);
py::dict statsDict(const planning::PlanStats& stats);
/// integrate_cloud's arguments: points (N, 3) or organized (H, W, 3), NaN for no return; pose the
/// 4x4 `frame`-to-world matrix; frame "sensor", "optical" or "world"; intrinsics None or
/// (fx, fy, cx, cy). Raises vantage.Error naming the argument (prefixed with `who`).
SensorCloud toSensorCloud(const py::handle& points, const py::handle& pose, const std::string& frame,
                          const py::handle& intrinsics, const std::string& who);

/// A should_stop for calls made with the GIL released: polls Python's signals (Ctrl-C) at most
/// every 50 ms, and stays true once one was raised (then throw py::error_already_set()).
struct SignalPoll {
  bool interrupted = false;
  std::chrono::steady_clock::time_point last = std::chrono::steady_clock::now();
  bool operator()() {
    if (interrupted) return true;
    const auto now = std::chrono::steady_clock::now();
    if (now - last < std::chrono::milliseconds(50)) return false;
    last = now;
    py::gil_scoped_acquire acquire;
    interrupted = PyErr_CheckSignals() != 0;
    return interrupted;
  }
};

void bindCore(py::module_& m);
void bindMap(py::module_& m);
void bindPlanning(py::module_& m);
void bindSim(py::module_& m);
void bindRecon(py::module_& m);

}  // namespace vantage::python
