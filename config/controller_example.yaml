# Reference ground-force phase-lock controller (example of a controller in the loop).
controller_example:
  ros__parameters:
    pilot:
      f_low: 10.0             # Hz
      f_high: 60.0            # Hz
      length: 6.0             # s
      taper: 0.25             # s
      amplitude: 0.0          # N; 0 takes plant.F (99.6 kN)
    sample_rate: 2000.0       # Hz, the simulator's accelerometer rate
    block_samples: 100        # 50 ms, the simulator's state block
    window: 0.1               # s
    k_phase: 0.5
    compensate_sensor_lag: true
    exit_when_done: false
    wait_for: simulator       # start once these nodes listen to the drive
