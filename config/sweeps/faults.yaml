# Faults and scenarios beyond the paper (docs/reliability.md), default law.
#   mobman-experiment --sweep config/sweeps/faults.yaml --out out/faults
# Times are simulated seconds; the transient from the paper's start takes
# about 10 s, so faults that should not mix with it start at 14 s.
duration: 20.0
cases:
  - name: nominal
  - name: force noise 0.5 N
    faults: {force_noise_std: 0.5, seed: 1}
  - name: force noise 2 N
    faults: {force_noise_std: 2.0, seed: 1}
  - name: force noise 0.5 N, 30 Hz filter
    set: [force_filter_cutoff=30.0]
    faults: {force_noise_std: 0.5, seed: 1}
  - name: force noise 2 N, 30 Hz filter
    set: [force_filter_cutoff=30.0]
    faults: {force_noise_std: 2.0, seed: 1}
  - name: force bias 1 N (sensor x)
    faults: {force_bias: [1.0, 0.0, 0.0]}
  - name: force bias 2 N (sensor z)
    faults: {force_bias: [0.0, 0.0, 2.0]}
  - name: force sensor drops 0.5 s
    faults: {force_drop: [14.0, 14.5]}
  - name: force sensor drops 0.5 s, no contact-loss mode
    set: [contact_loss_mode=false]
    faults: {force_drop: [14.0, 14.5]}
  - name: force sensor frozen 1 s
    faults: {force_freeze: [14.0, 15.0]}
  - name: 20 % of states lost
    faults: {state_loss: 0.2, seed: 2}
  - name: 50 % of states lost
    faults: {state_loss: 0.5, seed: 2}
  - name: states 5 ms late
    faults: {state_delay: 5}
  - name: states 20 ms late
    faults: {state_delay: 20}
  - name: arm and base +50 % mass
    set: [robot.platform_mass=7.5, robot.link1_mass=1.5, robot.link2_mass=0.75,
          robot.link3_mass=0.75]
  - name: arm and base -50 % mass
    set: [robot.platform_mass=2.5, robot.link1_mass=0.5, robot.link2_mass=0.25,
          robot.link3_mass=0.25]
  - name: disturbance x4
    set: [disturbance.amplitude=2.0]
  - name: stiffer surface (x10)
    set: [surface.contact_stiffness=200000.0, surface.contact_damping=950.0]
  - name: softer surface (/4)
    set: [surface.contact_stiffness=5000.0, surface.contact_damping=150.0]
  # alpha changes with c so that the tip still touches at t = 0 (theta3 = 0.1);
  # the controller still starts from alpha_hat = 0.005.
  - name: surface alpha 0.07
    set: [surface.alpha=0.07, surface.c=1.2075]
  - name: surface alpha 0.035
    set: [surface.alpha=0.035, surface.c=1.12875]
  - name: bump lifts the tip (40 N, 0.2 s)
    faults: {bump: [14.0, 14.2, 40.0]}
  - name: bump, no contact-loss mode
    set: [contact_loss_mode=false]
    faults: {bump: [14.0, 14.2, 40.0]}
