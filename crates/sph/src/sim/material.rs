//! The materials of a run: equation of state, strength, density bounds; and the artificial
//! stress's parameters.

use ricochet_units::Real;

use crate::eos::Eos;
use crate::strength::Strength;

/// A material of the run: equation of state, strength, and the density range it may reach.
#[derive(Debug, Clone, PartialEq)]
pub struct SphMaterial {
    /// Owned, so materials can come from files.
    pub name: String,
    pub eos: Eos,
    /// Densities outside (min, max) stop the run (kg/m3).
    pub density_bounds: (Real, Real),
    /// Deviatoric strength; `None` for a fluid.
    pub strength: Option<Strength>,
}

impl SphMaterial {
    /// A fluid (no strength).
    pub fn fluid(name: impl Into<String>, eos: Eos, density_bounds: (Real, Real)) -> Self {
        Self {
            name: name.into(),
            eos,
            density_bounds,
            strength: None,
        }
    }
}

/// Gray-Monaghan artificial stress: R_ij f^n with f = W(r) / W(dp).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ArtificialStress {
    /// epsilon (0.3 in Gray et al. 2001).
    pub epsilon: Real,
    /// n (4).
    pub exponent: i32,
    /// The initial particle spacing dp (m).
    pub spacing: Real,
}

impl ArtificialStress {
    /// Gray, Monaghan & Swift (2001)'s choice, epsilon 0.3 and n = 4, at spacing `dp` (m).
    pub fn gray(dp: Real) -> Self {
        Self {
            epsilon: 0.3,
            exponent: 4,
            spacing: dp,
        }
    }
}
