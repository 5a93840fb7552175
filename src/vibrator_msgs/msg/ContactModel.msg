# The contact law f(x) = k * x^n of the baseplate pad on rough ground (paper Eq. 3),
# where x [m] is the approach (settlement) of the pad and f [N] the total normal force.
# Published latched (reliable, transient-local) by the ground model.

string METHOD_FE = "fe"                  # [text] finite-element contact analysis
string METHOD_BEM = "bem"                # [text] boundary-element (half-space or finite depth)
string METHOD_CONFIGURED = "configured"  # [text] (k, n) given directly as parameters

std_msgs/Header header        # [s] stamp: when the model was computed; frame_id: "ground"

# --- the law and what it implies at the static load ---
float64 k                     # [N/m^n] contact stiffness coefficient, SI (pad-scaled)
float64 n                     # nondimensional contact exponent
float64 static_load           # [N] Ft, hold-down plus the vibrator's weight
float64 static_settlement     # [m] zs2 = (Ft/k)^(1/n)
float64 linearised_stiffness  # [N/m] n*k*zs2^(n-1), slope of f at the static load
float64 a2                    # nondimensional Taylor coefficient (n-1)/2 (paper Eq. 7)
float64 a3                    # nondimensional Taylor coefficient (n-1)(n-2)/6 (paper Eq. 7)

# --- the W-M surface it came from (paper Eq. 2; unused when method is "configured") ---
float64 fractal_dimension     # nondimensional D, in (2, 3)
float64 roughness_g           # [m] G, characteristic length scale
float64 sample_length         # [m] L
float64 cutoff_length         # [m] Ls
uint32 ridges                 # [1] M, number of superposed ridges
float64 gamma                 # nondimensional frequency density parameter (1.5 in the paper)
uint32 seed                   # [1] seed of the random phases

# --- materials ---
float64 pad_modulus           # [Pa] E1, baseplate pad
float64 ground_modulus        # [Pa] E2, ground
float64 pad_poisson           # nondimensional nu1
float64 ground_poisson        # nondimensional nu2
float64 equivalent_modulus    # [Pa] E', 1/E' = (1-nu1^2)/E1 + (1-nu2^2)/E2
float64 block_depth           # [m] depth of the deformable ground block (0 = half-space)
float64 pad_area              # [m^2] contact area of the baseplate pad

# --- provenance and fit quality ---
string method                 # [text] one of METHOD_*
float64 r_squared             # nondimensional coefficient of determination of the fit
float64 fit_min_displacement  # [m] smallest approach inside the fit window
float64 fit_max_displacement  # [m] largest approach inside the fit window
float64 k_ci_low              # [N/m^n] lower 95 % confidence bound of k (NaN if not fitted)
float64 k_ci_high             # [N/m^n] upper 95 % confidence bound of k (NaN if not fitted)
float64 n_ci_low              # nondimensional lower 95 % confidence bound of n (NaN if not fitted)
float64 n_ci_high             # nondimensional upper 95 % confidence bound of n (NaN if not fitted)
string cache_key              # [text] hash of every input, identifies a cached result
