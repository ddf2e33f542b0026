"""Dynamic identification: the standard inertial and drive parameters, the base (minimal) parameters, excitation
trajectories and least-squares estimation from measured torques (``eomgen excite``, ``eomgen identify``)."""
