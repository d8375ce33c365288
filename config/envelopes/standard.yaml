# The standard operating envelope of the default law (docs/reliability.md).
#   mobman-experiment --envelope config/envelopes/standard.yaml --samples 64 --seed 0 \
#       --jobs 2 --out out/envelope
# Each dimension is sampled independently (a Latin hypercube over all of them);
# `nominal` is the paper's value (config/scenarios/paper.yaml), the value of
# every other dimension in the one-at-a-time corners.
# maps_to: a scenario key, a controller parameter, faults.KEY or pose.*;
# mode: value (default), scale (times the value so far), ratio (times the
# case's value of `of`), steps (seconds as whole steps of the scenario's dt).
# SI units; angles in rad.
duration: 20.0
# surface.c = z_tip + alpha (x_tip^2 + y_tip^2) at the initial state, and the
# simulated sphere fitted from the tip's radius at t = 0 to its radius on the
# circle: the tip touches the surface at t = 0 in every case.
touch_at_start: true
# A tip that starts off the path meets a surface at another height than on it:
# theta3(0) (the paper's 0.1 m) is moved, where it must be, by the least that
# keeps it and the path's steady stroke this far (m) from the stroke's ends.
initial_stroke_band: 0.05

dimensions:
  surface_alpha:
    range: [0.025, 0.075]
    nominal: 0.05
    maps_to: surface.alpha
  alpha_hat_ratio:              # alpha_hat(0) = ratio x alpha (within surface_bounds)
    range: [0.1, 2.0]
    nominal: 0.1                # the paper's 0.005 for alpha = 0.05
    maps_to: surface_initial
    mode: ratio
    of: surface.alpha
  force:                        # lambda_d (N)
    range: [5.0, 20.0]
    nominal: 10.0
    maps_to: desired.force
  platform_mass:                # x the scenario's m_p
    range: [0.7, 1.5]
    nominal: 1.0
    maps_to: robot.platform_mass
    mode: scale
  arm_mass:                     # x each link mass (the inertias are kept)
    range: [0.5, 2.0]
    nominal: 1.0
    maps_to: [robot.link1_mass, robot.link2_mass, robot.link3_mass]
    mode: scale
  friction:                     # PyBullet multiplies the two: only the product acts
    range: [0.5, 1.0]
    nominal: 1.0
    maps_to: [robot.ground_friction, robot.wheel_friction]
  radius:                       # of the desired circle (m)
    range: [1.5, 2.5]
    nominal: 2.0
    maps_to: desired.radius
  rate:                         # |rate| of the circle (rad/s)
    range: [0.5, 1.0]
    nominal: 1.0
    maps_to: desired.rate
  direction:                    # -1: clockwise, the base driving backwards
    choices: [1, -1]
    nominal: 1
    maps_to: desired.rate
    mode: scale
  disturbance_amplitude:        # N
    range: [0.0, 2.0]
    nominal: 0.5
    maps_to: disturbance.amplitude
  disturbance_frequency:        # rad/s
    range: [0.0, 1.5]
    nominal: 1.0
    maps_to: disturbance.frequency
  force_noise:                  # N per sensor axis (white, seeded per case)
    range: [0.0, 0.5]
    nominal: 0.0
    maps_to: faults.force_noise_std
  state_latency:                # s, as whole steps of dt (0-5 steps at 1 ms)
    range: [0.0, 0.005]
    nominal: 0.0
    maps_to: faults.state_delay
    mode: steps
  # The initial state relative to the start of the circle (x, y) = (radius, 0),
  # heading 0. The paper's: no offset, heading pi/2, rolling backwards at 0.5 m/s.
  initial_offset:               # m, distance of the axle centre from the start
    range: [0.0, 0.5]
    nominal: 0.0
    maps_to: pose.offset
  initial_offset_direction:     # rad, direction of that offset
    range: [-3.141592653589793, 3.141592653589793]
    nominal: 0.0
    maps_to: pose.offset_direction
  initial_heading:              # rad: theta
    range: [-3.141592653589793, 3.141592653589793]
    nominal: 1.5707963267948966
    maps_to: pose.heading
  initial_speed:                # m/s forward: x_dot = -v sin(theta), y_dot = v cos(theta)
    range: [-0.5, 0.5]
    nominal: -0.5
    maps_to: pose.speed
