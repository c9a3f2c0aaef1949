#pragma once
/// @file
/// NewState of the paper's Algorithm 3: a bounded step from x_near toward x_rand that the robot
/// can actually make, and the exact replay of that motion (an edge is defined by its two end
/// states).
///
/// Motion model. Coordinates other than a differential-drive base move straight in joint space
/// (continuous joints the short way round), all with the same progress t. A differential-drive
/// base (x, y, theta) first drives one constant-curvature arc, then turns in place:
/// - the arc starts at (x0, y0) tangent to the heading theta0 and ends at (x1, y1); it drives
///   forward when the end lies ahead (c . h >= 0, c = chord, h = heading), else backward. With
///   phi the signed angle from the driving direction to the chord (|phi| <= pi/2), the arc has
///   length |c| phi / sin(phi) and turns the heading by 2 phi (a straight segment when phi = 0);
/// - then it turns in place by wrap(theta1 - theta0 - 2 phi).
/// The base never moves sideways. The arc takes the fraction A / (A + B) of t, with
/// A = w_xy L + w_theta |2 phi| and B = w_theta |turn| (w: distance weights), which makes the
/// first part of an edge an edge of its own (steer() relies on it).

#include "vantage/robot/robot_model.h"
#include "vantage/robot/state_space.h"

namespace vantage::robot {

/// The base part of an edge under the motion model above.
struct BaseMotion {
  double chord = 0.0;         ///< |(x1, y1) - (x0, y0)|, metres
  double direction = 1.0;     ///< +1 forward, -1 backward
  double alpha0 = 0.0;        ///< initial driving direction, radians (theta0, or theta0 + pi backward)
  double phi = 0.0;           ///< angle from the driving direction to the chord, radians, |phi| <= pi/2
  double arc_length = 0.0;    ///< metres
  double arc_turn = 0.0;      ///< heading change along the arc (2 phi), radians
  double turn = 0.0;          ///< turn in place after the arc, radians, in [-pi, pi)
  double arc_fraction = 1.0;  ///< share of the edge's progress t taken by the arc, in [0, 1]
};

class Steering {
 public:
  Steering() = default;
  Steering(StateSpace space, DifferentialDrive drive);

  [[nodiscard]] const StateSpace& space() const { return space_; }
  [[nodiscard]] const DifferentialDrive& drive() const { return drive_; }

  /// From `from` toward `toward` (clamped into the bounds), the state at most `max_step`
  /// (weighted distance) away along the motion model; `toward` itself when it is that close.
  /// Returns false when no motion is possible (max_step <= 0 or `toward` equals `from`).
  bool steer(const double* from, const double* toward, double max_step, double* out) const;
  /// The state at progress t in [0, 1] along the edge from -> to (t = 0 and 1 give the ends exactly).
  void interpolate(const double* from, const double* to, double t, double* out) const;
  /// d/dt and d^2/dt^2 of interpolate(from, to, t) per coordinate; at t = arc_fraction the turn
  /// in place's (the part that starts there). On the arc x and y turn with the driving direction
  /// (the second derivative is the arc's centripetal part), theta at 2 phi / arc_fraction.
  void derivatives(const double* from, const double* to, double t, double* d1, double* d2) const;
  /// The base part of the edge (chord 0 and turns 0 without a differential drive).
  [[nodiscard]] BaseMotion baseMotion(const double* from, const double* to) const;

 private:
  void interpolateWith(const BaseMotion& bm, const double* from, const double* to, double t,
                       double* out) const;
  StateSpace space_;
  DifferentialDrive drive_;
};

}  // namespace vantage::robot
