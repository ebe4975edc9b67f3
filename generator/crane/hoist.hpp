// Hoisting: the crane of eq. (1) with a rope length l(t) imposed by a velocity-controlled hoist
// drive. The equations of motion by Lagrange, the hoist's generalised force and the energy
// balance are derived in docs/design.md, section 1 ("Hoisting").
#pragma once
#include "crane/crane_file.hpp"
#include "crane/model.hpp"
#include "crane/sim.hpp"

#include <vector>

namespace empcc {

// From time t on, the drive is to reach rope speed `speed` (clamped to +-v_max).
struct HoistCommand {
    double t = 0;
    double speed = 0;
};

// The hoist drive: it follows the commanded rope speed at accelerations of at most a_max and
// brakes at a_max so as to stop exactly at l_min or l_max. Its motion is planned once, exactly,
// as segments of constant acceleration: no integration error, the limits hold to rounding.
class HoistDrive {
  public:
    // commands: strictly increasing times; l0 in [l_min, l_max]; planned on [0, t_end].
    HoistDrive(const HoistSettings& limits, double l0, const std::vector<HoistCommand>& commands, double t_end);

    RopeMotion at(double t) const { return at(t, t); }
    // The polynomial of the segment holding t_segment, evaluated at t: an RK4 step takes all its
    // stages from the segment of its midpoint, so a switch on the step grid costs no order.
    RopeMotion at(double t, double t_segment) const;

    const HoistSettings& limits() const { return limits_; }

  private:
    struct Segment {
        double t0, l0, v0, a;
    };
    HoistSettings limits_;
    std::vector<Segment> segments_;  // t0 increasing, the first at 0
};

// The generalised force Q_l the drive exerts along the rope to impose r (minus the rope
// tension): mp (l'' + x'' sin theta - l theta'^2 - g cos theta).
double hoist_force(const CraneParams& p, const Vec4& x, double u, const RopeMotion& r);

// Kinetic plus potential energy T + V (V = 0 at the rope's suspension height).
double crane_energy(const CraneParams& p, const Vec4& x, const RopeMotion& r);

// The crane with its hoist: the state stays (x, x', theta, theta'), the rope is the drive's.
struct HoistingPlant {
    CraneParams crane;
    HoistDrive drive;
};

// x(t + h) by one RK4 step, the rope taken from the drive's segment at t + h/2.
Vec4 hoisting_step(const HoistingPlant& plant, double t, const Vec4& x, double u, double h);

// simulate() on the hoisting plant: the same sampling and sub-steps; the controller sees the
// drive's rope length at each sample and the trajectory records the rope per sub-step.
Trajectory simulate(const HoistingPlant& plant, const RopeController& controller, const Reference& w1, const Vec4& x0,
                    const SimSettings& settings);
// The same with a controller blind to the rope (designed at one length).
Trajectory simulate(const HoistingPlant& plant, const Controller& controller, const Reference& w1, const Vec4& x0,
                    const SimSettings& settings);

}  // namespace empcc
