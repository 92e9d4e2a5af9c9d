// The physics of the example, free of DDS: a simulated motor and the position loop that makes
// it follow the load the encoder measures. main.cpp runs one step of it per estimate.
#pragma once

#include <numbers>

namespace controller {

// A motor with inertia and viscous friction: J dv/dt = torque - b v.
struct Motor {
  double inertia = 1e-4;   // J [kg m^2]
  double friction = 1e-3;  // b [N m s/rad]
  double position = 0.0;   // [rad]
  double velocity = 0.0;   // [rad/s]

  // One period with the torque held, as a drive holds its current set point until the next
  // update. Semi-implicit Euler: the velocity first, then the position with the new velocity;
  // unlike explicit Euler it does not pump energy into the loop at this step size.
  void step(double torque, double dt) {
    velocity += dt * (torque - friction * velocity) / inertia;
    position += dt * velocity;
  }
};

// What the motor must follow at one sample instant: the load's estimated state.
struct Reference {
  double position;      // [rad]
  double velocity;      // [rad/s]
  double acceleration;  // [rad/s^2]
};

struct Gains {
  double kp;  // [N m/rad]
  double kd;  // [N m s/rad]
};

// With the feed-forward below cancelling J a and b v, the tracking error e = x_ref - x_motor
// obeys J e'' + (b + Kd) e' + Kp e = 0. Both poles at 2 pi f (critically damped: no
// overshoot) gives Kp = J w^2 and Kd = 2 J w - b.
inline Gains gains_for(const Motor& motor, double bandwidth_hz) {
  const double w = 2.0 * std::numbers::pi * bandwidth_hz;
  return {motor.inertia * w * w, 2.0 * motor.inertia * w - motor.friction};
}

// The control law. The feed-forward does most of the work, so it is only as good as the
// estimated velocity and acceleration: a noisy estimate goes straight into the torque.
inline double torque_for(const Motor& motor, const Gains& gains, const Reference& ref) {
  const double feed_forward = motor.inertia * ref.acceleration + motor.friction * ref.velocity;
  return feed_forward + gains.kp * (ref.position - motor.position) +
         gains.kd * (ref.velocity - motor.velocity);
}

}  // namespace controller
