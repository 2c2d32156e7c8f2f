//! The particles, a structure of arrays.

use ricochet_units::Real;

use crate::math::Tensor;

/// The particles, structure of arrays (SI).
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Particles<const D: usize> {
    pub x: Vec<[Real; D]>,
    pub v: Vec<[Real; D]>,
    pub mass: Vec<Real>,
    pub rho: Vec<Real>,
    /// Specific internal energy (J/kg).
    pub e: Vec<Real>,
    /// Smoothing length (m).
    pub h: Vec<Real>,
    /// Body index (projectile, plate, ...).
    pub body: Vec<u16>,
    /// Index into the run's materials.
    pub material: Vec<u16>,
    /// Deviatoric stress (Pa), in-plane components.
    pub s: Vec<Tensor<D>>,
    /// Equivalent plastic strain.
    pub eps_p: Vec<Real>,
    /// Johnson-Cook damage in [0, 1].
    pub damage: Vec<Real>,
    /// Particles held at their initial velocity (a clamp, a rigid wall).
    pub fixed: Vec<bool>,
    /// Identity: the index the particle was pushed with. Reordering permutes the arrays;
    /// errors and output name particles by this id.
    pub id: Vec<u32>,
}

impl<const D: usize> Particles<D> {
    pub fn len(&self) -> usize {
        self.x.len()
    }
    pub fn is_empty(&self) -> bool {
        self.x.is_empty()
    }
}
