//! The discrete-element engine: Hertz–Mindlin (no-slip) with damping, Coulomb
//! limit, CDT/EPSD rolling resistance, JKR adhesion, analytic walls, O(N)
//! neighbour search and a deterministic parallel time loop.
//!
//! One concept per file:
//! - [`material`]: solid materials and the per-pair interaction table (E*, G*, β, μ, μ_r, γ).
//! - [`hertz`]: the Hertz–Mindlin normal/tangential law (paper Eqs. 3–16).
//! - [`jkr`]: JKR adhesion (paper Eqs. 18–20), contact radius from overlap, pull-off.
//! - [`rolling`]: CDT (paper Eq. 17) and EPSD rolling resistance.
//! - [`clump`]: rigid multi-sphere clumps (mass properties, quaternion integration).
//! - [`contact`]: one contact evaluated from geometry + kinematics + history.
//! - `batch`: four non-adhesive contacts at a time in AVX2 lanes, bit-identical to [`contact`].
//! - [`insertion`]: seeded random filling of a region with non-overlapping spheres.
//! - [`particles`]: the structure-of-arrays particle store.
//! - [`neighbour`]: cell grid, Verlet list with skin, history carried across rebuilds.
//! - [`par`]: parallel loops that run inline when rayon has one thread.
//! - [`team`]: the engine's own spinning thread team for the time loop.
//! - [`walls`]: analytic walls (plane, cylinder) with optional removal step.
//! - [`params`]: [`params::SimParams`], every numeric knob with its default and unit.
//! - [`timestep`]: Rayleigh time (standard form and the paper's Eq. 21) and the dt limit.
//! - [`diagnostics`]: energies, momenta and the blow-up detector.
//! - [`world`]: the integrator (velocity Verlet) and the parallel deterministic time loop.

mod batch;
pub mod clump;
pub mod contact;
pub mod diagnostics;
pub mod hertz;
pub mod insertion;
pub mod jkr;
pub mod material;
pub mod neighbour;
pub mod par;
pub mod params;
pub mod particles;
pub mod rolling;
pub mod team;
pub mod timestep;
pub mod walls;
pub mod world;

/// The 3-vector type used throughout the engine.
pub type V3 = nalgebra::Vector3<f64>;

pub use material::{InteractionProps, InteractionTable, Material};
pub use params::{CoulombLimit, RollingModel, SimParams};
pub use particles::Particles;
pub use walls::{Wall, WallShape};
pub use world::{BlowUp, World};
