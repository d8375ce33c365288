# The ablation of docs/theory.md: the printed law, the default, each fix off
# in turn, and gains either side of the chosen ones. Paper scenario, 20 s.
#   mobman-experiment --sweep config/sweeps/ablation.yaml --out out/ablation
duration: 20.0
cases:
  - name: paper
    controller: controller_paper.yaml
  - name: paper + effort limits
    controller: controller_paper.yaml
    set: [saturate_efforts=true]
  - name: default
  - name: no effort limits
    set: [saturate_efforts=false]
  - name: no reference bounds
    set: [bound_references=false]
  - name: surface law (41)
    set: [surface_from_force=false]
  - name: one alpha (tied W_hat)
    set: [surface_isotropic=true]
  - name: no force integral
    set: [force_integral=false]
  - name: measured accel in Y1
    set: [drop_measured_acceleration=false]
  - name: no contact-loss mode
    set: [contact_loss_mode=false]
  - name: no projection/floors
    set: [adaptive_projection=false]
  - name: with tau_h (40)
    set: [use_tau_h=true]
  - name: K_sigma diag(30, 8, 5, 5, 5)
    set: ['k_sigma=[30.0, 8.0, 5.0, 5.0, 5.0]']
  - name: speed_max 3, a_lat 4
    set: [speed_max=3.0, lateral_accel_max=4.0]
  - name: k_x 2, k_theta 3
    set: [k_x=2.0, k_theta=3.0]
  - name: k_x 8, k_theta 12
    set: [k_x=8.0, k_theta=12.0]
  # The start, the base loop, traction, the governed clock and 21-25 (docs/theory.md).
  - name: no start maneuver (before 17)
    set: [start_maneuver=false]
  - name: chained loop (before 18)
    set: [auto_pose_tracker=false]
  - name: neither (before 17 and 18)
    set: [start_maneuver=false, auto_pose_tracker=false]
  - name: no traction control (before 19)
    set: [traction_control=false]
  - name: slip_threshold 0.1
    set: [slip_threshold=0.1]
  - name: no reference governor (before 20)
    set: [reference_governor=false]
  - name: K_sigma base 20 (before 21)
    set: ['k_sigma=[20.0, 20.0, 1.0, 1.0, 1.0]']
  - name: no start stroke check (before 22)
    set: [start_stroke_check=false]
  - name: no integral hold at the stroke ends (before 23)
    set: [integral_stop_band=0.0]
  - name: no arm weight cap (before 24)
    set: [arm_weight_max=0.0]
  - name: no re-planned start (before 25)
    set: [replan_distance=0.0]
  - name: no start within the grip (before 26)
    set: [start_grip=false]
  - name: no force_tilt (before 27)
    set: [force_tilt=false]
  - name: no start detours (before 28)
    set: [start_detour=false]
  - name: start_stroke_tolerance 1 (before 28)
    set: [start_stroke_tolerance=1.0]
  - name: K_a = I (before 29)
    set: ['k_a=[1.0, 1.0]']
  - name: grip at two poses only (before 30)
    set: [start_grip_along=false]
  - name: traction_recovery 0.5 (before 31)
    set: [traction_recovery=0.5]
  - name: start_yaw_accel 2
    set: [start_yaw_accel=2.0]
  - name: start_accel 0.5
    set: [start_accel=0.5]
  - name: chained loop, paper k0, k1
    set: [auto_pose_tracker=false, k0=30.0, k1=200.0]
  - name: chained loop, k0, k1 = 3, 3
    set: [auto_pose_tracker=false, k0=3.0, k1=3.0]
  - name: chained loop, k0, k1 = 10, 10
    set: [auto_pose_tracker=false, k0=10.0, k1=10.0]
  # The changes of this round (docs/theory.md, 14-16), on the paper scenario and on
  # the scenarios that showed the need for them.
  - name: K_sigma = I (before 14)
    set: ['k_sigma=[1.0, 1.0, 1.0, 1.0, 1.0]']
  - name: no tool inertia (15)
    set: [tool_inertia=false]
  - name: surface_gain 10 (before 16)
    set: [surface_gain=10.0]
  - name: circle_offset
    scenario: circle_offset.yaml
  - name: circle_offset, K_sigma = I
    scenario: circle_offset.yaml
    set: ['k_sigma=[1.0, 1.0, 1.0, 1.0, 1.0]']
  - name: tilted_plane
    scenario: tilted_plane.yaml
  - name: tilted_plane, no tool inertia
    scenario: tilted_plane.yaml
    set: [tool_inertia=false]
  - name: tilted_plane, surface_gain 10
    scenario: tilted_plane.yaml
    set: [surface_gain=10.0]
  - name: figure_eight
    scenario: figure_eight.yaml
    duration: 30.0
  - name: figure_eight, k_x 2, k_theta 4
    scenario: figure_eight.yaml
    duration: 30.0
    set: [k_x=2.0, k_theta=4.0]
