# A block of drive-force samples at a fixed rate: the actuator force F_d(t) that pushes the
# baseplate down (+F_d on m2) and the reaction mass up (-F_d on m1). Published by the sweep
# generator or by an external controller; the simulator applies each sample at its own time.

uint8 STATUS_START = 0        # [enum] first block of a sweep
uint8 STATUS_RUNNING = 1      # [enum] any block between the first and the last
uint8 STATUS_END = 2          # [enum] last block of a sweep
uint8 STATUS_IDLE = 3         # [enum] listen time between sweeps (force is zero)

std_msgs/Header header        # [s] stamp: time of the first sample (sim or wall clock)
builtin_interfaces/Time first_sample_time  # [s] time of force[0]; equals header.stamp
float64 sample_rate           # [Hz] rate of the samples, > 0
uint64 first_sample_index     # [1] index of force[0] in the publisher's continuous sample stream
float64[] force               # [N] drive force samples
float64[] frequency           # [Hz] instantaneous frequency of each sample (0 if unknown)
float64[] phase               # [rad] instantaneous phase of each sample (0 if unknown)
uint32 sweep_id               # [1] increments with each sweep
uint8 status                  # [enum] one of STATUS_*
