//! The solver bodies of a scene as the diagnostics see them: each part's name, role, material,
//! spacing, thickness, outward normal, particles and mass. The builder makes them; the
//! symmetry planes, the pruning and the debris observer read them.

use ricochet_units::Real;
use serde::Serialize;

/// What a body (one particle body of the solver) is to the diagnostics.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum PartRole {
    Projectile,
    Bumper,
    Plate,
    RearWall,
    Other,
}

/// One solver body: a projectile, a box, or one plate of a lattice or Whipple shield.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Part {
    /// The plate's name for lattice plates (`p1-left`, `rear_wall[1]`), else the body's.
    pub name: String,
    /// The scene body it came from.
    pub body: String,
    pub role: PartRole,
    pub material: String,
    pub spacing_m: Real,
    /// Plate thickness (m); 0 for other bodies.
    pub thickness_m: Real,
    /// The plate's unit normal in scene coordinates (x, y, z), oriented away from the aim
    /// point (the side debris leaves through); +z for other bodies.
    pub normal: [Real; 3],
    pub particles: usize,
    pub mass_kg: Real,
}
