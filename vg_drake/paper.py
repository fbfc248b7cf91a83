"""The paper's values (Zlajpah & Petric 2020, Sec. 4 and Fig. 9), each written once: the defaults of the
configs that use them refer to these."""

DAMPING_N_S_PER_M = 20.0  # D, along positions
STIFFNESS_N_PER_M = 2000.0  # K, across the path
FILTER_CUTOFF_PER_S = 400.0  # D/M of the force filter (Eq. 18)
PATH_SPEED_MAX_M_PER_S = 0.25  # the path-speed bound of Eq. 37 (Fig. 9)
JOINT_SPEED_MAX_RAD_PER_S = 1.0  # the joint-speed bound of Eq. 39 (Fig. 9)
