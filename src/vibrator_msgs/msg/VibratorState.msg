# A block of simulator states at a fixed rate. Displacements are about the static equilibrium,
# positive downward into the ground (paper Eq. 1); velocities and accelerations likewise.

std_msgs/Header header        # [s] stamp: time of the first sample; frame_id: "baseplate"
float64 sample_rate           # [Hz] rate of the samples
uint64 first_sample_index     # [1] index of z1[0] in this topic's stream at sample_rate (0 = start)
float64[] z1                  # [m] reaction-mass displacement
float64[] z1_dot              # [m/s] reaction-mass velocity
float64[] z1_ddot             # [m/s^2] reaction-mass acceleration
float64[] z2                  # [m] baseplate displacement
float64[] z2_dot              # [m/s] baseplate velocity
float64[] z2_ddot             # [m/s^2] baseplate acceleration
float64[] contact_force       # [N] total normal force of the ground on the pad, f(z2 + zs2) >= 0
float64[] ground_force        # [N] true dynamic force into the ground (see docs/model.md)
float64[] weighted_sum_force  # [N] ground-force estimate -(m1*z1_ddot + m2*z2_ddot)
float64[] drive_force         # [N] drive force applied at this sample
uint8[] in_contact            # [1] 1 while the pad touches the ground, 0 when decoupled
uint32 sweep_id               # [1] sweep id of the drive being applied (0 if none)
