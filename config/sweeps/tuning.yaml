# The sensitivity study of docs/tuning.md: each group moves one set of gains or
# options below and above its default, every variant on the same seeded cases of
# the standard envelope (no corners), 20 s each.
#   python -m mobman_experiment.tuning --out out/tuning
envelope: standard.yaml
samples: 16
seed: 0
groups:
  base velocity loop (K_sigma on u1, u2):
    - name: default (80, 80)
    - name: 20, 20
      set: ['k_sigma=[20.0, 20.0, 1.0, 1.0, 1.0]']
    - name: 160, 160
      set: ['k_sigma=[160.0, 160.0, 1.0, 1.0, 1.0]']
  arm velocity loop (K_sigma on the arm):
    - name: default (1, 1, 1)
    - name: '0.3'
      set: ['k_sigma=[80.0, 80.0, 0.3, 0.3, 0.3]']
    - name: '3'
      set: ['k_sigma=[80.0, 80.0, 3.0, 3.0, 3.0]']
  arm position loop (K_a on theta1, theta2):
    - name: default (10, 10)
    - name: 1, 1 (before 29)
      set: ['k_a=[1.0, 1.0]']
    - name: 3, 3
      set: ['k_a=[3.0, 3.0]']
    - name: 30, 30
      set: ['k_a=[30.0, 30.0]']
  pose tracker (k_x, k_theta):
    - name: default (4, 6)
    - name: 2, 3
      set: [k_x=2.0, k_theta=3.0]
    - name: 8, 12
      set: [k_x=8.0, k_theta=12.0]
  force loop (k_lambda, k_force_integral):
    - name: default (0.5, 2)
    - name: 0.25, 1
      set: [k_lambda=0.25, k_force_integral=1.0]
    - name: 1, 4
      set: [k_lambda=1.0, k_force_integral=4.0]
  surface estimator (surface_gain):
    - name: default (1)
    - name: '0.3'
      set: [surface_gain=0.3]
    - name: '3'
      set: [surface_gain=3.0]
  start maneuver (start_accel, start_yaw_accel):
    - name: default (1, 1)
    - name: 0.5, 0.5
      set: [start_accel=0.5, start_yaw_accel=0.5]
    - name: 2, 2
      set: [start_accel=2.0, start_yaw_accel=2.0]
  traction (slip_threshold, traction_recovery):
    - name: default (0.3, 2)
    - name: 'off'
      set: [traction_control=false]
    - name: 0.1, 2
      set: [slip_threshold=0.1]
    - name: 1, 2
      set: [slip_threshold=1.0]
    - name: 0.3, 0.5 (before 31)
      set: [traction_recovery=0.5]
    - name: 0.3, 5
      set: [traction_recovery=5.0]
  reference governor (governor_deadband, governor_scale):
    - name: default (0.05, 0.2)
    - name: 'off'
      set: [reference_governor=false]
    - name: 0.02, 0.1
      set: [governor_deadband=0.02, governor_scale=0.1]
    - name: 0.1, 0.5
      set: [governor_deadband=0.1, governor_scale=0.5]
  arm robust weight (arm_weight_max):
    - name: default (100)
    - name: 'off'
      set: [arm_weight_max=0.0]
    - name: '30'
      set: [arm_weight_max=30.0]
    - name: '300'
      set: [arm_weight_max=300.0]
