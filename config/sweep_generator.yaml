# Sweep generator: the field test's 3-120 Hz sweep (paper Sec. 3.3). Units are SI.
sweep_generator:
  ros__parameters:
    sweep:
      type: linear            # linear | logarithmic | stepped
      direction: up           # up | down
      f_low: 3.0              # Hz
      f_high: 120.0           # Hz
      length: 20.0            # s
      taper: 0.25             # s, cosine taper at each end
      db_per_octave: 3.0      # logarithmic sweeps only
      stepped_steps: 40       # stepped sine only
      stepped_dwell: 1.0      # s, stepped sine only
    amplitude:
      mode: newtons           # newtons | drive_level
      force: 0.0              # N; 0 takes plant.F (99.6 kN)
      drive_level: 31.78      # % of Ft, used when mode is drive_level
    sample_rate: 10000.0      # Hz, the simulator's internal rate
    block_period: 0.02        # s
    repeat_count: 1
    listen_time: 2.0          # s
    autostart: true
    autostart_wait_for: simulator   # start when the simulator listens
    replay:
      file: ""                # .csv (t, force) or .mcap / bag directory with DriveBlocks
      topic: /drive
    lead_time: 0.1            # s
    lookahead: 0.5            # s, slack against a busy machine
    exit_when_done: false
