# Live analysis: amplitudes, jumps and Poincare sections during a sweep.
analysis:
  ros__parameters:
    window_periods: 4.0
    jump_ratio: 1.5
    poincare:
      min_points: 32
      tolerance: 1.0e-3
    publish_period: 0.5       # s
