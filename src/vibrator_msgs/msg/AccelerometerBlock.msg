# A block of accelerometer samples at the sensor rate, one sensor per message (frame_id names it:
# "reaction_mass" or "baseplate"). The axis is +z up (REP-103): a = -z_ddot of VibratorState.

std_msgs/Header header        # [s] stamp: time of the first sample; frame_id: sensor frame
float64 sample_rate           # [Hz] sensor output rate
uint64 first_sample_index     # [1] index of acceleration[0] in this topic's stream at sample_rate
float64[] acceleration        # [m/s^2] measured: filtered, scaled, biased, noisy, clipped
float64[] acceleration_ideal  # [m/s^2] the same anti-alias filter, no sensor errors
uint8[] clipped               # [1] 1 where the measured sample hit the sensor range
float64 range                 # [m/s^2] full-scale range, symmetric
