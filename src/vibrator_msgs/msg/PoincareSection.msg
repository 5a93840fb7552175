# Stroboscopic Poincare section of the baseplate at one drive frequency (a stepped-sine dwell),
# sampled once per forcing period at a fixed phase.

std_msgs/Header header        # [s] stamp: time of the last point
uint32 sweep_id               # [1] sweep of the dwell
float64 frequency             # [Hz] drive frequency of the dwell
float64 omega                 # nondimensional Omega = 2*pi*frequency / omega_s
float64 phase                 # [rad] drive phase at which the section is taken
float64[] z2                  # [m] baseplate displacement at the section
float64[] z2_dot              # [m/s] baseplate velocity at the section
float64[] x2                  # nondimensional z2 / zs2
float64[] x2_dot              # nondimensional dx2/dtau = z2_dot / (zs2 * omega_s)
uint32 period                 # [1] detected period p (0 = none up to the maximum tested)
float64 tolerance             # nondimensional relative tolerance used to call two points equal
bool chaotic                  # [1] true when the 0-1 test says chaos
float64 chaos_k               # nondimensional Gottwald-Melbourne K (near 0 regular, near 1 chaotic)
