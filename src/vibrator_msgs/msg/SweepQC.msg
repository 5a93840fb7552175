# Per-sweep quality-control attributes as vibroseis controllers report them, computed from the
# weighted-sum ground force against the pilot sweep (method in docs).

std_msgs/Header header        # [s] stamp: end of the sweep
uint32 sweep_id               # [1] sweep the summary belongs to
float64 duration              # [s] analysed length of the sweep
float64 fundamental_force_mean   # [N] mean amplitude of the fundamental ground force
float64 fundamental_force_peak   # [N] largest amplitude of the fundamental ground force
float64 phase_error_mean      # [deg] mean phase of ground force minus pilot
float64 phase_error_rms       # [deg] RMS phase error
float64 phase_error_peak      # [deg] largest absolute phase error
float64 thd_mean              # [%] mean total harmonic distortion
float64 thd_peak              # [%] largest total harmonic distortion
float64[] frequency           # [Hz] window centre frequencies of the per-window values below
float64[] fundamental_force   # [N] per-window fundamental amplitude
float64[] phase_error         # [deg] per-window phase error
float64[] thd                 # [%] per-window THD
