# Gains and options of the default law (every fix on), and the
# controller node's own parameters. Generated from
# mobman_control/params.py (python -m mobman_control.params_docs);
# docs/theory.md gives the reasons.
controller:
  ros__parameters:
    # eta filter rate k0 (1/s) of (28)
    k0: 5.0
    # heading error gain k1 of (28)
    k1: 6.0
    # chained-form gain k2 of s3 = e3 + k2 e2 u_d1
    k2: 1.0
    # chained-form gain k3 on s3 in u2
    k3: 1.0
    # K_a: arm position gains on theta1, theta2 (1/s) of (28); docs/theory.md, change 29
    k_a: [10.0, 10.0]
    # K_u1: integral gains on the arm velocity error of (30) (not given in the paper)
    k_u1: [1.0, 1.0]
    # pose tracker: gain (1/s) on the forward position error
    k_x: 4.0
    # pose tracker: gain (1/m^2) on the lateral position error, times v_d
    k_y: 8.0
    # pose tracker: gain (1/s) on the heading error
    k_theta: 6.0
    # K_sigma: feedback on sigma per coordinate u1, u2, theta1, theta2, theta3
    k_sigma: [80.0, 80.0, 1.0, 1.0, 1.0]
    # gamma_i: adaptation rates of c_hat_i in (43)
    gamma: [0.1, 0.1, 0.1, 0.1, 0.1]
    # beta_i: weights of the robust terms of (38)
    beta: [1.0, 1.0, 1.0, 1.0, 1.0]
    # initial c_hat_i
    c_hat_initial: [1.0, 1.0, 1.0, 1.0, 1.0]
    # b_delta1, b_delta2: bounds of the surface-error rate of Assumption 2.4
    b_delta: [1.0, 1.0]
    # floor added to rho_i = q_i = 1/(1+t)^2 (boundary layer of the robust term)
    decay_floor: 0.05
    # floor added to the leakage h_i = 1/(1+t)^2 of (43)
    leak_floor: 0.01
    # largest weight of the robust term -weight sigma of (38) on the arm coordinates theta1, theta2, theta3 (the base entries keep all of it); 0 = no cap
    arm_weight_max: 100.0
    # K_lambda: force error feedback of (38)
    k_lambda: 0.5
    # K_vartheta: rate of the force filter (29) on the arm coordinates
    k_vartheta: 0.01
    # integral gain on the force error along the estimated normal (1/s)
    k_force_integral: 2.0
    # the force integral holds while theta3 is within this distance (m) of an end of its stroke; 0 = never
    integral_stop_band: 0.002
    # cutoff (Hz) of a first-order low-pass on the measured contact force; 0 = off
    force_filter_cutoff: 0.0
    # force (N) above which the tip counts as in contact
    contact_threshold: 1.0
    # time (s) below contact_threshold before the contact-loss mode starts
    contact_loss_delay: 0.02
    # speed (m/s) of the tip towards the surface in the contact-loss mode
    approach_speed: 0.05
    # gain (N s/m) on the normal speed error in the contact-loss mode
    approach_gain: 50.0
    # initial estimate of the surface parameter alpha (W_hat = [a, a])
    surface_initial: 0.005
    # rate (1/s) of the normalised force-direction surface estimator
    surface_gain: 1.0
    # projection interval of W_hat
    surface_bounds: [0.001, 0.5]
    # projection bound of omega_hat of (42)
    omega_hat_max: 1.0
    # projection bound of each c_hat_i
    c_hat_max: 100.0
    # lower projection bound of each c_hat_i (keeps the robust term alive in long runs)
    c_hat_min: 0.4
    # boundary layer of the saturation that replaces sgn(sigma) in (40), Remark 4.2
    sat_width: 0.05
    # limits of tau_l, tau_r (N m), tau_1, tau_2 (N m), tau_3 (N)
    effort_limits: [10.0, 10.0, 20.0, 20.0, 30.0]
    # bound of eta (rad/s)
    eta_max: 2.0
    # bound of the forward speed reference (m/s)
    speed_max: 2.5
    # bound of the size of the reference lateral acceleration v u1 (m/s^2)
    lateral_accel_max: 3.0
    # start maneuver: top forward speed (m/s)
    start_speed: 0.5
    # start maneuver: largest forward acceleration (m/s^2)
    start_accel: 1.0
    # start maneuver: top yaw rate of its turns in place (rad/s)
    start_yaw_rate: 1.0
    # start maneuver: largest yaw acceleration (rad/s^2)
    start_yaw_accel: 1.0
    # start stroke check: stroke (m) to keep from each end of theta3 along the maneuver
    start_stroke_margin: 0.03
    # start stroke check: the factor the starting surface estimate may be off by; the check predicts theta3 on W_hat / k, W_hat and k W_hat and keeps the least stroke (docs/theory.md, change 28; 1: on W_hat alone)
    start_stroke_tolerance: 2.0
    # traction: wheel slip (m/s, wheel rim speed against the ground under it) that counts as slipping
    slip_threshold: 0.3
    # traction: rate (1/s) at which the wheel-torque factor falls while a wheel slips
    traction_decay: 10.0
    # traction: rate (1/s) at which the factor climbs back to 1 once both grip (change 31: 0.5 before)
    traction_recovery: 2.0
    # traction: the lowest wheel-torque factor
    traction_floor: 0.2
    # reference governor: distance of the base from its reference (m) below which the reference runs on its schedule
    governor_deadband: 0.05
    # reference governor: distance beyond the deadband (m) over which the reference's rate falls by a factor e
    governor_scale: 0.2
    # reference governor: rate (1/s) at which the reference's rate follows its target
    governor_bandwidth: 2.0
    # reference governor: largest change of the reference's rate (1/s)
    governor_rate_limit: 0.5
    # reference governor: a base farther than this (m) from its reference gets a new start maneuver from where it is onto the task where its reference had got to; 0 = never
    replan_distance: 0.5
    # reference governor: the least time (s) between two planned starts
    replan_hold: 3.0
    # clip efforts to effort_limits (wheels together, keeping their ratio) with anti-windup on every integrator
    saturate_efforts: true
    # bound eta, the forward speed and the lateral acceleration of the reference
    bound_references: true
    # estimate one alpha for the rotationally symmetric surface (W_hat = [a, a]) instead of the two entries of W_hat separately
    surface_isotropic: false
    # estimate the surface from the measured force direction instead of (41)
    surface_from_force: true
    # integral action on the force error along the estimated normal
    force_integral: true
    # leave the measured-acceleration term out of Y1 (it closes an algebraic loop)
    drop_measured_acceleration: true
    # put the tool's centripetal inertia m (w x v_tip) back into the measured contact force
    tool_inertia: true
    # start maneuver: when the estimated surface predicts that the planned turns take theta3 past start_stroke_margin of a stroke end, take the other facing or a turn the other way, whichever keeps the most stroke
    start_stroke_check: true
    # start maneuver: when start_stroke_check finds that the planned turns leave the stroke, also try plans that first turn in place and drive 0.4 m, so that their turns sweep the tip elsewhere (docs/theory.md, change 28)
    start_detour: true
    # take the measured force into the world frame with the base's roll and pitch from its IMU (the controller's imu topic, sensor_msgs/Imu, paired by stamp; the simulator's publish_imu) instead of taking the base as level
    force_tilt: true
    # start maneuver: keep its accelerations within what the wheels' grip (plant.*) leaves once the surface's push on the tip is held: start_accel and start_yaw_accel scaled down together, to no less than a quarter (change 26)
    start_grip: true
    # start_grip: take the surface's push along the planned start too (where its turns and drives take the tip), and plan it again with the limits that leaves (change 30); false: only where the tip is and where it will be on the reference
    start_grip_along: true
    # plan the reference from the robot's first measured state onto the path's start (brake, turn, drive, turn; then the path from rest) instead of tracking the path from wherever the robot starts
    start_maneuver: true
    # run the path on a clock that slows down while the base is more than governor_deadband from its reference, so that the base catches up at no more than the path's speed (change 20)
    reference_governor: true
    # scale both wheel torques down while a wheel slips (wheel speed against odometry by more than slip_threshold) and back up once they grip
    traction_control: true
    # desired.tracker auto: follow every path with the pose tracker (beyond the paper); false: auto takes the paper's chained loop (28) for paths that keep turning
    auto_pose_tracker: true
    # add the surface-error compensation tau_h of (40)
    use_tau_h: false
    # out of contact for contact_loss_delay, push with lambda_d alone and brake the approach along the estimated normal to approach_speed
    contact_loss_mode: true
    # project W_hat, omega_hat and c_hat to their bounds, floor the leakage and boundary layer
    adaptive_projection: true
    # adaptive: the robust adaptive law; computed_torque: the same kinematic and force loops with the inverse dynamics of model_urdf and the known surface surface_initial in place of the adaptive terms (a baseline)
    law: 'adaptive'
    # computed_torque: path of the robot's URDF it takes its inertias from; '' when the program that builds the law hands it the URDF itself
    model_urdf: ''
    # r: wheel radius (m)
    robot.wheel_radius: 0.5
    # l: half the distance between the wheels (m)
    robot.half_axle: 0.5
    # d: axle centre to the theta1 axis, forward (m)
    robot.arm_offset: 0.5
    # half length of link 1 (the column is 2 l1) (m)
    robot.l1: 0.5
    # half length of link 2 (m)
    robot.l2: 0.15
    # height of the theta1 joint above the ground (m)
    robot.arm_base_height: 0.55
    # force sensor origin to the tip point along the stroke (m)
    robot.tool_length: 0.1
    # theta3 travel: the prismatic joint moves in [0, stroke] (m)
    robot.stroke: 0.3
    # mass of the tool beyond the force sensor (kg): its weight is taken out of the reading
    robot.tool_mass: 0.05
    # the desired path of the axle centre (docs/tasks.md: which desired.* keys each kind reads)
    desired.path: 'circle'
    # circle, ellipse, lemniscate: centre, x (m, odom frame)
    desired.center_x: 0.0
    # circle, ellipse, lemniscate: centre, y (m, odom frame)
    desired.center_y: 0.0
    # circle: radius of the desired circle of the axle centre (m)
    desired.radius: 2.0
    # circle, ellipse, lemniscate: angular rate (rad/s) of the path parameter; not 0; < 0 clockwise
    desired.rate: 1.0
    # ellipse: semi-axis along x; lemniscate: half width (m)
    desired.a: 2.0
    # ellipse: semi-axis along y (m)
    desired.b: 1.0
    # line: start, x (m)
    desired.start_x: 0.0
    # line: start, y (m)
    desired.start_y: 0.0
    # line: heading theta (rad); the base moves along (-sin, cos) of it
    desired.heading: 0.0
    # line: length (m)
    desired.length: 4.0
    # waypoints: x0, y0, x1, y1, ... (m, odom frame; at least two points)
    desired.points: [0.0, 0.0, 2.0, 0.0]
    # line, waypoints: top forward speed (m/s)
    desired.speed: 0.5
    # line, waypoints: largest forward acceleration (m/s^2)
    desired.accel: 0.5
    # waypoints: largest lateral acceleration (m/s^2); 0 = desired.accel
    desired.lateral_accel: 0.0
    # waypoints: largest yaw rate (rad/s); 0 = no bound
    desired.yaw_rate: 0.0
    # enter the path from rest: its speed rises smoothly from 0 over this time (s); 0 starts on the path at its full speed (the paper)
    desired.ramp_time: 0.0
    # base loop: chained (the paper (28): needs a path that keeps turning), unicycle (a pose tracker, beyond the paper) or auto (unicycle while auto_pose_tracker is true; else chained when the yaw rate u_d1 of the path stays at or above desired.tracker_min_yaw_rate in size)
    desired.tracker: 'auto'
    # auto: the smallest size of u_d1 (rad/s) over the path for the chained loop
    desired.tracker_min_yaw_rate: 0.2
    # desired theta1 of the arm (rad)
    desired.theta1: 1.5707963267948966
    # desired theta2 of the arm (rad)
    desired.theta2: 1.5707963267948966
    # lambda_d: desired contact force (N); a live change is reached at desired.force_ramp
    desired.force: 10.0
    # rate (N/s) at which lambda_d moves to a new desired.force; 0 steps at once
    desired.force_ramp: 5.0
    # the surface the law assumes, of unknown parameters W: paraboloid (about surface.center_*), plane (unknown tilt and height) or polynomial (surface.terms)
    surface.model: 'paraboloid'
    # paraboloid, polynomial: the centre of the surface, x (m, odom frame)
    surface.center_x: 0.0
    # paraboloid, polynomial: the centre of the surface, y (m, odom frame)
    surface.center_y: 0.0
    # polynomial: its terms, out of x2 y2 xy x y in (x - center_x, y - center_y), each with an unknown coefficient
    surface.terms: 'x2 y2'
    # the whole robot (kg), for the traction check and the start's grip (start_grip)
    plant.mass: 7.05
    # height of the robot's centre of mass (m), for the tipping check
    plant.com_height: 0.7129432624113475
    # the robot's centre of mass ahead of the axle, the arm at its task pose (m), for the wheel check
    plant.com_x: 0.08780141843971631
    # the front casters ahead of the axle (m), free-rolling supports; 0 = none (wheel check)
    plant.front_support_x: 1.0
    # the rear outriggers behind the axle (m, negative), free-rolling supports; 0 = none (wheel check)
    plant.rear_support_x: -0.5
    # the rear outriggers' gap to the ground at rest (m): where lambda_d lifts the base's front, the stroke check predicts it resting back on them; 0 = level
    plant.rear_support_clearance: 0.01
    # sin of the steepest inclination of the surface under the tip (the surface's push on the frictionless tip is lambda_d times it), for the wheel check; 0 leaves the push out
    plant.incline: 0.2019093511740032
    # the lowest wheel-ground friction coefficient expected, for the traction check and the start's grip (start_grip)
    plant.friction: 1.0
    # what the prismatic joint carries: link 3 and the tool (kg)
    plant.stroke_mass: 0.55
    # the share of the wheels' grip the path's own accelerations may use, and the start maneuver's (start_grip); the rest is left to the feedback (traction check)
    plant.grip_share: 0.65
    # the control period dt (s) the law assumes for its first step; later steps use the measured time between states (at most 10 dt)
    control_period: 0.001
    # joint names in effort order [wheel_left, wheel_right, arm_1, arm_2, arm_3]: commands are published in this order, joint states are matched by these names
    joints: ['wheel_left_joint', 'wheel_right_joint', 'arm_joint_1', 'arm_joint_2', 'arm_joint_3']
    # frame_id a wrench must carry; any other frame is refused
    sensor_frame: 'tip_ft_sensor'
    # frame_id odometry must carry (the frame of the desired path)
    odom_frame: 'odom'
    # child_frame_id odometry must carry (the axle-centre frame its twist is given in)
    base_frame: 'base_link'
    # check the task at start and on every ~/reference with plant.* (traction, the inner wheel, tipping, the stroke's force); an infeasible task is refused: zero efforts, diagnostics ERROR
    plant.check: true
    # a paired state older than this (s, node clock) is refused; with none for this long, zero efforts are published
    state_timeout: 0.1
    # publish ~/state (tracking errors and estimates) every cycle
    publish_state: true
    # rows of ~/state per message: 1 sends each cycle as it is computed (layout [fields]); n > 1 sends n cycles at once (layout [cycles, fields]), n times fewer messages, none left out
    state_batch: 1
    # how messages are written and read: cdr (serialised bytes with the package's codec), messages (rclpy message objects) or auto (cdr if its start-up self-check passes)
    wire_format: 'auto'
    # after this long (wall s) without its peer the node says which topics it waits on and what remapping is probably missing (then once a minute); 0 never
    peer_hint_after: 5.0
    # rate (Hz, node clock) of ~/markers: the desired path and the estimated surface about the tip; 0 publishes none
    marker_rate: 1.0
    # ~/tare is refused when the reading is farther than this (N) from the tool's weight: the tool may be in contact
    tare_max_offset: 1.0
    # ~/tare is refused while any base or joint rate exceeds this (m/s, rad/s)
    tare_max_speed: 0.01
