//! The discrete-element engine: Hertz–Mindlin (no-slip) with damping, Coulomb
//! limit, CDT/EPSD rolling resistance, JKR adhesion, rigid multi-sphere clumps,
//! analytic walls, O(N) neighbour search and a deterministic parallel time loop.
