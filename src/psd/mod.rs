//! Particle-size distributions fitted to volume-weighted Mastersizer quantiles (Table 3).
