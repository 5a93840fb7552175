# Amplitude against instantaneous drive frequency, accumulated as a sweep progresses.

uint8 SWEEP_UP = 0            # [enum] frequency increasing
uint8 SWEEP_DOWN = 1          # [enum] frequency decreasing

std_msgs/Header header        # [s] stamp: time of the newest point
uint32 sweep_id               # [1] sweep the curve belongs to
uint8 sweep_direction         # [enum] SWEEP_UP or SWEEP_DOWN
bool complete                 # [1] true once the sweep has ended
float64 omega_s               # [rad/s] linearised natural frequency used to form omega
float64[] frequency           # [Hz] instantaneous drive frequency of each point
float64[] omega               # nondimensional Omega = 2*pi*frequency / omega_s
float64[] amplitude_z1        # [m] reaction-mass half peak-to-peak displacement
float64[] amplitude_z2        # [m] baseplate half peak-to-peak displacement
float64[] amplitude_a1        # [m/s^2] reaction-mass half peak-to-peak acceleration
float64[] amplitude_a2        # [m/s^2] baseplate half peak-to-peak acceleration
float64[] contact_loss_fraction  # nondimensional fraction of the window out of contact
