#include "vantage/planning/trajectory.h"

#include <array>

namespace vantage::planning {

namespace {

/// Appends the point at `local` seconds into `phase` of the edge from -> to.
void addPoint(const PlanningContext& context, const double* from, const double* to, const EdgePhase& phase,
              double local, double time, int waypoint, Trajectory& out) {
  const int n = context.dimension();
  thread_local std::vector<double> x, d1, d2;
  x.resize(n);
  d1.resize(n);
  d2.resize(n);
  double u = 0.0, rate = 0.0, acc = 0.0;
  phase.ramp.at(local, u, rate, acc);
  const double share = phase.t_end - phase.t_begin;
  const double t = local <= 0.0 ? phase.t_begin : phase.t_begin + share * u;
  context.interpolate(from, to, t, x.data());
  context.edgeDerivatives(from, to, t, d1.data(), d2.data());
  const double t_rate = share * rate, t_acc = share * acc;
  for (int i = 0; i < n; ++i) {
    out.positions.push_back(x[i]);
    out.velocities.push_back(d1[i] * t_rate);
    out.accelerations.push_back(d1[i] * t_acc + d2[i] * t_rate * t_rate);
  }
  out.time_from_start.push_back(time);
  out.waypoint.push_back(waypoint);
}

}  // namespace

Trajectory timePath(const PlanningContext& context, const std::vector<std::vector<double>>& path) {
  Trajectory out;
  out.joint_names = context.coordinateNames();
  out.dof = context.dimension();
  if (path.empty()) return out;
  double start = 0.0;  // the edge's start time: motionTime() summed in path order, as measurePath does
  std::array<EdgePhase, kMaxEdgePhases> phases;
  for (std::size_t k = 0; k + 1 < path.size(); ++k) {
    const double* from = path[k].data();
    const double* to = path[k + 1].data();
    const int count = context.edgePhases(from, to, phases.data());
    double phase_start = start;
    bool first = true;
    for (int p = 0; p < count; ++p) {
      const EdgePhase& phase = phases[static_cast<std::size_t>(p)];
      const double duration = phase.ramp.duration();
      if (!(duration > 0.0)) continue;
      const double ramp = phase.ramp.rampTime();
      // The phase's start (a waypoint for the edge's first phase), then its corners.
      addPoint(context, from, to, phase, 0.0, phase_start, first ? static_cast<int>(k) : -1, out);
      first = false;
      if (ramp > 0.0) {
        addPoint(context, from, to, phase, ramp, phase_start + ramp, -1, out);
        if (duration - ramp > ramp) addPoint(context, from, to, phase, duration - ramp, phase_start + duration - ramp, -1, out);
      }
      phase_start += duration;
    }
    if (first) {  // an edge that takes no time: its start is still a waypoint
      addPoint(context, from, to, EdgePhase{0.0, 0.0, MotionRamp{}}, 0.0, start, static_cast<int>(k), out);
    }
    start += context.motionTime(from, to);
  }
  for (double q : path.back()) out.positions.push_back(q);
  out.velocities.insert(out.velocities.end(), static_cast<std::size_t>(out.dof), 0.0);
  out.accelerations.insert(out.accelerations.end(), static_cast<std::size_t>(out.dof), 0.0);
  out.time_from_start.push_back(start);
  out.waypoint.push_back(static_cast<int>(path.size()) - 1);
  return out;
}

}  // namespace vantage::planning
