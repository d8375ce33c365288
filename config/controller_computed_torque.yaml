# The computed-torque baseline (docs/baselines.md): the default law's kinematic
# and force loops with the inverse dynamics of the robot's URDF (model_urdf) and
# the known surface (surface_initial, the paper's true alpha) in place of the
# adaptive terms. mobman-experiment hands it the URDF and alpha of its scenario;
# the controller node needs model_urdf. Generated from mobman_control/params.py
# and mobman_control/controllers.py (python -m mobman_control.params_docs).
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
    gamma: [0.0, 0.0, 0.0, 0.0, 0.0]
    # beta_i: weights of the robust terms of (38)
    beta: [1.0, 1.0, 1.0, 1.0, 1.0]
    # initial c_hat_i
    c_hat_initial: [0.0, 0.0, 0.0, 0.0, 0.0]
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
    surface_initial: 0.05
    # rate (1/s) of the normalised force-direction surface estimator
    surface_gain: 0.0
    # projection interval of W_hat
    surface_bounds: [0.001, 0.5]
    # projection bound of omega_hat of (42)
    omega_hat_max: 1.0
    # projection bound of each c_hat_i
    c_hat_max: 100.0
    # lower projection bound of each c_hat_i (keeps the robust term alive in long runs)
    c_hat_min: 0.0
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
    law: 'computed_torque'
    # computed_torque: path of the robot's URDF it takes its inertias from; '' when the program that builds the law hands it the URDF itself
    model_urdf: ''
