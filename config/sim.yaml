# The simulator node's parameters, with their defaults. Generated from
# mobman_control/params.py (python -m mobman_control.params_docs).
sim:
  ros__parameters:
    # scenario YAML file; '' is the package's config/scenarios/paper.yaml
    scenario: ''
    # lockstep: one physics step per command for the state just published; realtime: step on a wall-clock timer at dt
    mode: 'lockstep'
    # hold the last valid command at most this long (sim s), then zero efforts; 0 holds it forever
    command_timeout: 0.05
    # lockstep: step without a command after waiting this long (wall s); 0 waits forever
    lockstep_timeout: 1.0
    # joint names in the order of the values of ~/effort_commands
    joints: ['wheel_left_joint', 'wheel_right_joint', 'arm_joint_1', 'arm_joint_2', 'arm_joint_3']
    # frame_id of ~/odom
    odom_frame: 'odom'
    # child_frame_id of ~/odom (the axle-centre frame, x forward)
    base_frame: 'base_link'
    # frame_id of ~/wrench
    sensor_frame: 'tip_ft_sensor'
    # publish ~/imu (sensor_msgs/Imu in base_frame: the base's orientation, no rates) with each state, for a controller with force_tilt
    publish_imu: true
    # publish ~/ground_truth (what only the simulator knows) each step; lockstep then also waits for its subscriber
    publish_ground_truth: false
    # publish /clock when sim time has advanced at least this much (s) since the last one, and whenever it goes back; 0 publishes every step. Keep it well under the controller's state_timeout
    clock_period: 0.0
    # steps of ~/ground_truth per message: 1 sends each step (layout [fields]); n > 1 sends n steps at once (layout [steps, fields]), none left out
    ground_truth_batch: 1
    # fault injection: a YAML mapping of mobman_sim.sensor_faults.Faults keys, e.g. '{force_noise_std: 0.5, state_loss: 0.2}'; '' none
    faults: ''
    # /diagnostics turns WARN when more than this share of the steps of the last held_command_window ran on a held command (none new since the step before)
    held_command_warn_share: 0.05
    # the sliding window (sim s) of held_command_share
    held_command_window: 1.0
    # publish ~/markers (visualization_msgs/MarkerArray) this often (Hz of sim time); 0 never
    marker_rate: 20.0
    # record every topic of the graph into this new folder (a rosbag2 MCAP bag) from the simulator's own process, which the loop's messages reach without another process's wake-ups; '' none
    bag: ''
    # how the bag takes the volatile topics: reliable (nothing lost) or best_effort (what it misses is counted)
    bag_reliability: 'reliable'
    # how messages are written and read: cdr (serialised bytes with the package's codec), messages (rclpy message objects) or auto (cdr if its start-up self-check passes)
    wire_format: 'auto'
    # after this long (wall s) without its peer the node says which topics it waits on and what remapping is probably missing (then once a minute); 0 never
    peer_hint_after: 5.0
