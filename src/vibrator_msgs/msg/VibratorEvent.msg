# A discrete event of the vibrator: contact loss (decoupling), regain, end stop, rejected input.

uint8 CONTACT_LOSS = 1        # [enum] pad left the ground: contact force reached zero
uint8 CONTACT_REGAIN = 2      # [enum] pad touched the ground again
uint8 END_STOP = 3            # [enum] reaction-mass stroke limit reached
uint8 INPUT_REJECTED = 4      # [enum] a DriveBlock was rejected (see detail)
uint8 PARAMETERS_CHANGED = 5  # [enum] contact model or plant parameters applied

std_msgs/Header header        # [s] stamp: time of the event
uint8 type                    # [enum] one of the constants above
uint64 sample_index           # [1] simulator sample index of the event
float64 relative_stroke       # [m] z1 - z2 at the event
float64 contact_force         # [N] contact force at the event
string detail                 # [text] human-readable explanation
