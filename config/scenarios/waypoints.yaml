# A path through four waypoints: a C2 spline timed from rest to rest at up to
# 0.4 m/s (0.3 m/s^2 forward and lateral), 16.8 s long, then at rest at
# the last point; over a paraboloid (alpha = 0.02) about the middle of the points.
robot:
  wheel_radius: 0.5          # r
  half_axle: 0.5             # l
  arm_offset: 0.5            # d: axle centre to the theta1 axis
  l1: 0.5                    # link 1: column 2 l1 = 1.0 m
  l2: 0.15                   # link 2: 2 l2 = 0.3 m
  stroke: 0.3                # theta3 in [0, 0.3] m
  platform_mass: 5.0         # m_p, wheels and casters included
  wheel_mass: 0.5
  caster_mass: 0.05
  platform_yaw_inertia: 2.5  # I_p about the platform COM (vertical axis)
  chassis_com_x: -0.12        # counterweight behind the axle: robot COM near the axle
  chassis_length: 1.6
  chassis_width: 0.8
  chassis_thickness: 0.1
  chassis_rear: 0.55
  wheel_width: 0.06
  wheel_collision: sphere     # a rim contact of a cylinder slips 1.4 % on the circle
  arm_base_height: 0.55      # theta1 joint on the chassis top
  link1_mass: 1.0            # m1
  link2_mass: 0.5            # m2
  link3_mass: 0.5            # m3
  link1_inertia: 1.0         # I1
  link2_inertia: 0.5         # I2
  link3_inertia: 0.5         # I3 (paper: 0.5 + m3 theta3^2)
  tool_mass: 0.05
  tool_length: 0.1           # sensor origin to the tip point
  tip_radius: 0.02
  caster_radius: 0.05
  front_caster_x: 1.0
  front_caster_y: 0.6
  rear_caster_x: -0.5
  rear_caster_y: 0.6
  rear_caster_clearance: 0.01
  wheel_friction: 1.0
  ground_friction: 1.0

surface:                     # a paraboloid about the middle
  shape: paraboloid
  center_x: 1.75
  center_y: 0.0
  alpha: 0.02
  c: 1.0415345127264888  # the tip touches at t = 0 with theta3 = 0.15
  kind: sphere                 # fitted on the band the tip runs on (docs/model.md)
  fit_rho_min: 1.0
  fit_rho_max: 2.45
  grid_spacing: 0.01        # (kind: heightfield only)
  grid_half_extent: 3.0
  contact_stiffness: 20000.0
  contact_damping: 300.0

initial:                     # at rest on the start of the path
  x: 0.0
  y: 0.0
  theta: -0.7840555586551077
  theta1: 1.5707963267948966
  theta2: 1.5707963267948966
  theta3: 0.15
  x_dot: 0.0
  y_dot: 0.0
  theta_dot: 0.0
  theta1_dot: 0.0
  theta2_dot: 0.0
  theta3_dot: 0.0

desired:
  path: waypoints
  points: [[0.0, 0.0], [1.5, 1.0], [3.0, 0.5], [3.5, -1.0]]
  speed: 0.4
  accel: 0.3
  theta1: 1.5707963267948966
  theta2: 1.5707963267948966
  force: 10.0                # lambda_d

disturbance:
  enabled: true
  amplitude: 0.5
  frequency: 1.0

effort_limits:
  wheel: 20.0
  joint1: 30.0
  joint2: 30.0
  joint3: 50.0

dt: 0.001
duration: 25.0
gravity: 9.81
solver_iterations: 50
