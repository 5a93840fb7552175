# A jump of the steady-state amplitude detected during a sweep (paper Sec. 4.3).

uint8 JUMP_UP = 0             # [enum] amplitude jumps to a larger value
uint8 JUMP_DOWN = 1           # [enum] amplitude jumps to a smaller value
uint8 SWEEP_UP = 0            # [enum] frequency increasing
uint8 SWEEP_DOWN = 1          # [enum] frequency decreasing

std_msgs/Header header        # [s] stamp: time of the jump
uint32 sweep_id               # [1] sweep during which the jump occurred
uint8 sweep_direction         # [enum] SWEEP_UP or SWEEP_DOWN
uint8 jump_direction          # [enum] JUMP_UP or JUMP_DOWN
string mass                   # [text] "baseplate" or "reaction_mass"
float64 frequency             # [Hz] drive frequency at the jump
float64 omega                 # nondimensional Omega = 2*pi*frequency / omega_s
float64 amplitude_before      # [m] displacement amplitude before the jump
float64 amplitude_after       # [m] displacement amplitude after the jump
