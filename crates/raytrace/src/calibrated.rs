//! The debris model calibrated on SPH: a table of single-plate shots (`ricochet sph calibrate`,
//! docs/ray-tracing.md, "The calibrated debris model") over incidence, plate thickness over
//! projectile diameter and impact speed, read by [`CalibratedModel`].
//!
//! Each grid point is one SPH run of a sphere on a plate: the material behind the plate's rear
//! face at the end (the transmitted cloud: projectile and plate fragments) and in front of its
//! struck face (the ricochet cloud and the spray thrown back), their mass over the projectile's
//! and their kinetic energy over its initial kinetic energy, and the half-angle each spreads at.
//! Between grid points the model interpolates linearly in each axis; outside the grid it takes
//! the nearest edge (and says so in [`CalibratedModel::clamped`]). The trajectory equations'
//! regimes still decide which clouds exist; the table decides how much each carries.
//!
//! A cloud that has left a plate is not a sphere: it spreads at the table's half-angle, and it
//! meets the next plate as the sphere of its areal density ([`equivalent_ratio`]): its mass
//! (the projectile's share and the plate fragments it carries) over the disc it has spread to.
//! That is the plug model's own argument (the plate's areal density against the debris') with
//! the debris' areal density followed along the path instead of held at the projectile's.

use serde::{Deserialize, Serialize};

use crate::model::{Child, DebrisModel, ImpactContext, Outcome};
use crate::RaytraceError;
use ricochet_units::{to_deg, Real};

/// The format tag of a calibration table.
pub const CALIBRATION_FORMAT: &str = "ricochet-debris-calibration/1";

/// The table the project ships (`data/debris-calibration.json`, made by the command in its
/// `provenance`).
pub const EMBEDDED_CALIBRATION: &str = include_str!("../../../data/debris-calibration.json");

/// How the table was made.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Provenance {
    /// The command that writes this table.
    pub command: String,
    /// `ricochet_scene::RESULTS_VERSION` of the runs.
    pub results_version: u32,
    /// `2d` or `3d`.
    pub dimension: String,
    pub plate_material: String,
    pub projectile_material: String,
    pub diameter_mm: Real,
    pub particles_through_plate: Real,
    /// When the split is read (the runs' end time, in words).
    pub read_at: String,
}

/// One single-plate SPH run.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CalibrationPoint {
    pub incidence_deg: Real,
    pub thickness_over_diameter: Real,
    pub speed_km_s: Real,
    /// Behind the rear face: mass over the projectile's (projectile and plate material),
    /// kinetic energy over the projectile's initial, and the momentum's angle from the normal.
    pub transmitted_mass_ratio: Real,
    pub transmitted_energy_fraction: Real,
    pub transmitted_angle_deg: Real,
    /// The transmitted cloud's spread: the half-angle of its cone (deg; `bumper_split`'s
    /// `spread_half_angle_deg`).
    pub transmitted_spread_deg: Real,
    /// In front of the struck face: the same, the angle from the plate's surface; and the
    /// projectile's own mass fraction there (the paper's ricochet fraction, Fig. 3).
    pub ricochet_mass_ratio: Real,
    pub ricochet_energy_fraction: Real,
    pub ricochet_angle_deg: Real,
    pub ricochet_projectile_mass_fraction: Real,
    pub ricochet_spread_deg: Real,
    /// The run's folder name under the calibration's output.
    pub run: String,
}

/// A calibration table (the file's schema, docs/ray-tracing.md).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CalibrationTable {
    pub format: String,
    pub about: String,
    pub provenance: Provenance,
    /// The grid's axes, each strictly increasing.
    pub incidence_deg: Vec<Real>,
    pub thickness_over_diameter: Vec<Real>,
    pub speed_km_s: Vec<Real>,
    /// One point per grid node.
    pub points: Vec<CalibrationPoint>,
}

fn table_error(what: String) -> RaytraceError {
    RaytraceError::Calibration(what)
}

impl CalibrationTable {
    /// Reads and checks a table: its format tag, axes, one finite point per node.
    pub fn parse(text: &str) -> Result<Self, RaytraceError> {
        let t: Self = serde_json::from_str(text).map_err(|e| table_error(e.to_string()))?;
        t.check()?;
        Ok(t)
    }

    /// The shipped table.
    pub fn embedded() -> Result<Self, RaytraceError> {
        Self::parse(EMBEDDED_CALIBRATION)
    }

    fn check(&self) -> Result<(), RaytraceError> {
        if self.format != CALIBRATION_FORMAT {
            return Err(table_error(format!(
                "format `{}`, expected `{CALIBRATION_FORMAT}`",
                self.format
            )));
        }
        for (name, axis, lo, hi) in [
            ("incidence_deg", &self.incidence_deg, 0.0, 90.0),
            (
                "thickness_over_diameter",
                &self.thickness_over_diameter,
                0.0,
                10.0,
            ),
            ("speed_km_s", &self.speed_km_s, 0.0, 30.0),
        ] {
            if axis.is_empty() || axis.windows(2).any(|w| w[1] <= w[0]) {
                return Err(table_error(format!(
                    "{name}: {axis:?} is not a non-empty, strictly increasing list"
                )));
            }
            if let Some(v) = axis.iter().find(|v| !(lo..=hi).contains(*v)) {
                return Err(crate::invalid(name, v, &format!("{lo} to {hi}")));
            }
        }
        let nodes =
            self.incidence_deg.len() * self.thickness_over_diameter.len() * self.speed_km_s.len();
        if self.points.len() != nodes {
            return Err(table_error(format!(
                "{} points for a grid of {nodes} nodes",
                self.points.len()
            )));
        }
        let mut seen = vec![false; nodes];
        for p in &self.points {
            let fields = [
                ("transmitted_mass_ratio", p.transmitted_mass_ratio, 20.0),
                (
                    "transmitted_energy_fraction",
                    p.transmitted_energy_fraction,
                    1.5,
                ),
                ("ricochet_mass_ratio", p.ricochet_mass_ratio, 20.0),
                ("ricochet_energy_fraction", p.ricochet_energy_fraction, 1.5),
                (
                    "ricochet_projectile_mass_fraction",
                    p.ricochet_projectile_mass_fraction,
                    1.0,
                ),
            ];
            for (name, v, hi) in fields {
                if !(0.0..=hi).contains(&v) {
                    return Err(crate::invalid(
                        &format!("points[{}].{name}", p.run),
                        v,
                        &format!("0 to {hi}"),
                    ));
                }
            }
            for (name, v) in [
                ("transmitted_spread_deg", p.transmitted_spread_deg),
                ("ricochet_spread_deg", p.ricochet_spread_deg),
            ] {
                if !(0.0..90.0).contains(&v) {
                    return Err(crate::invalid(
                        &format!("points[{}].{name}", p.run),
                        v,
                        "0 to 90 deg",
                    ));
                }
            }
            let Some(k) = self.index(p) else {
                return Err(table_error(format!(
                    "point `{}` ({} deg, t/d {}, {} km/s) is not on the grid",
                    p.run, p.incidence_deg, p.thickness_over_diameter, p.speed_km_s
                )));
            };
            if seen[k] {
                return Err(table_error(format!("grid node of `{}` given twice", p.run)));
            }
            seen[k] = true;
        }
        Ok(())
    }

    fn index(&self, p: &CalibrationPoint) -> Option<usize> {
        let at = |axis: &[Real], v: Real| axis.iter().position(|a| (a - v).abs() < 1e-9);
        let i = at(&self.incidence_deg, p.incidence_deg)?;
        let j = at(&self.thickness_over_diameter, p.thickness_over_diameter)?;
        let k = at(&self.speed_km_s, p.speed_km_s)?;
        Some((i * self.thickness_over_diameter.len() + j) * self.speed_km_s.len() + k)
    }
}

/// Where `v` falls on `axis`: the two nodes and the weight of the upper one (clamped), and
/// whether it was outside.
fn bracket(axis: &[Real], v: Real) -> (usize, usize, Real, bool) {
    let n = axis.len();
    if n == 1 || v <= axis[0] {
        return (0, 0, 0.0, v < axis[0] - 1e-9 && n > 0);
    }
    if v >= axis[n - 1] {
        return (n - 1, n - 1, 0.0, v > axis[n - 1] + 1e-9);
    }
    let k = axis.windows(2).position(|w| v < w[1]).unwrap_or(n - 2);
    (k, k + 1, (v - axis[k]) / (axis[k + 1] - axis[k]), false)
}

/// The interpolated split at one impact.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CalibratedSplit {
    pub transmitted_mass_ratio: Real,
    pub transmitted_energy_fraction: Real,
    pub ricochet_mass_ratio: Real,
    pub ricochet_energy_fraction: Real,
    pub transmitted_spread_deg: Real,
    pub ricochet_spread_deg: Real,
    /// The impact was outside the table in some axis (the edge's value was taken).
    pub clamped: bool,
}

/// The debris model read from a [`CalibrationTable`] ([module docs](self)).
#[derive(Debug, Clone, PartialEq)]
pub struct CalibratedModel {
    pub table: CalibrationTable,
    /// Node values by index: (t mass, t energy, r mass, r energy, t spread, r spread).
    values: Vec<[Real; 6]>,
}

impl CalibratedModel {
    pub fn new(table: CalibrationTable) -> Self {
        let mut values = vec![[0.0; 6]; table.points.len()];
        for p in &table.points {
            if let Some(k) = table.index(p) {
                values[k] = [
                    p.transmitted_mass_ratio,
                    p.transmitted_energy_fraction,
                    p.ricochet_mass_ratio,
                    p.ricochet_energy_fraction,
                    p.transmitted_spread_deg,
                    p.ricochet_spread_deg,
                ];
            }
        }
        Self { table, values }
    }

    /// The shipped calibration.
    pub fn embedded() -> Result<Self, RaytraceError> {
        Ok(Self::new(CalibrationTable::embedded()?))
    }

    /// The split at incidence `deg`, thickness over diameter `td` and speed `km_s`.
    pub fn split(&self, deg: Real, td: Real, km_s: Real) -> CalibratedSplit {
        let t = &self.table;
        let (a0, a1, wa, ca) = bracket(&t.incidence_deg, deg);
        let (b0, b1, wb, cb) = bracket(&t.thickness_over_diameter, td);
        let (c0, c1, wc, cc) = bracket(&t.speed_km_s, km_s);
        let (nb, nc) = (t.thickness_over_diameter.len(), t.speed_km_s.len());
        let mut out = [0.0; 6];
        for (i, wi) in [(a0, 1.0 - wa), (a1, wa)] {
            for (j, wj) in [(b0, 1.0 - wb), (b1, wb)] {
                for (k, wk) in [(c0, 1.0 - wc), (c1, wc)] {
                    let w = wi * wj * wk;
                    if w == 0.0 {
                        continue;
                    }
                    let v = &self.values[(i * nb + j) * nc + k];
                    for q in 0..6 {
                        out[q] += w * v[q];
                    }
                }
            }
        }
        CalibratedSplit {
            transmitted_mass_ratio: out[0],
            transmitted_energy_fraction: out[1],
            ricochet_mass_ratio: out[2],
            ricochet_energy_fraction: out[3],
            transmitted_spread_deg: out[4],
            ricochet_spread_deg: out[5],
            clamped: ca || cb || cc,
        }
    }

    /// Whether an impact falls outside the table.
    pub fn clamped(&self, c: &ImpactContext) -> bool {
        self.split_of(c).clamped
    }

    fn split_of(&self, c: &ImpactContext) -> CalibratedSplit {
        self.split(to_deg(c.incidence), equivalent_ratio(c), c.speed / 1e3)
    }
}

/// The plate's thickness over the diameter of the sphere with the incoming cloud's areal
/// density: a sphere of diameter `d` has `rho (2/3) d` per unit of its cross-section, a cloud of
/// `m` projectile masses spread over a disc of diameter `D` has `m rho (2/3) d^3 / D^2`, so it
/// meets the plate as a sphere of `m d^3 / D^2` ([module docs](self)). The material crossed is
/// the thickness: a joint's extra thickness counts as a thicker plate. At the first impact
/// (`m` = 1, `D` = `d`) it is the plate's thickness over the projectile's diameter.
pub fn equivalent_ratio(c: &ImpactContext) -> Real {
    let d = c.projectile_diameter.max(1e-12);
    let big = c.cloud_diameter.max(d);
    let equivalent = c.ray_mass.max(1e-12) * d * d * d / (big * big);
    c.crossed_thickness / equivalent
}

/// A child of `mass` (over the incoming mass) carrying `energy` (over the incoming energy),
/// spreading at `spread_deg`.
fn child(mass: Real, energy: Real, spread_deg: Real) -> Option<Child> {
    (mass > 0.0 && energy > 0.0).then(|| Child {
        mass_ratio: mass,
        speed_ratio: (energy / mass).sqrt(),
        spread: spread_deg.to_radians().tan(),
    })
}

impl DebrisModel for CalibratedModel {
    fn outcome(&self, c: &ImpactContext) -> Outcome {
        let s = self.split_of(c);
        Outcome {
            transmitted: if c.regime.has_transmission() {
                child(
                    s.transmitted_mass_ratio,
                    s.transmitted_energy_fraction,
                    s.transmitted_spread_deg,
                )
            } else {
                None
            },
            ricochet: if c.regime.has_ricochet() {
                child(
                    s.ricochet_mass_ratio,
                    s.ricochet_energy_fraction,
                    s.ricochet_spread_deg,
                )
            } else {
                None
            },
        }
    }
    fn name(&self) -> &str {
        "calibrated"
    }
}
