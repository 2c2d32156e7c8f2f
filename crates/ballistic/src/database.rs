//! The Whipple test database (pyBLOSSUM, MIT licence, `data/pyblossum/`) as typed shots, and its
//! companion material table. Rows that cannot be used are kept as [`Rejected`] with the reason,
//! never dropped silently.

use std::collections::BTreeMap;

use ricochet_units::{deg, g_cm3, km_s, ksi, mpa, Real, PA_PER_GPA};

use crate::BleError;

/// The shot outcome as the database records it.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Outcome {
    /// `P`: the rear wall was perforated (or had detached spall).
    Perforated,
    /// `NP`.
    NotPerforated,
}

/// One test shot (SI).
#[derive(Debug, Clone, PartialEq)]
pub struct Shot {
    /// 1-based line in the file.
    pub line: usize,
    pub source: String,
    pub id: String,
    pub projectile_material: String,
    pub projectile_density: Real,
    pub diameter: Real,
    /// Obliquity (rad).
    pub angle: Real,
    pub velocity: Real,
    pub bumper_material: String,
    pub bumper_density: Real,
    pub bumper_thickness: Real,
    pub spacing: Real,
    pub wall_material: String,
    pub wall_density: Real,
    pub wall_yield: Real,
    pub wall_thickness: Real,
    pub outcome: Outcome,
}

impl Shot {
    /// The shot's Whipple shield, as the equations take it.
    pub fn shield(&self) -> crate::WhippleShield {
        crate::WhippleShield {
            bumper_thickness: self.bumper_thickness,
            bumper_density: self.bumper_density,
            spacing: self.spacing,
            wall_thickness: self.wall_thickness,
            wall_density: self.wall_density,
            wall_yield: self.wall_yield,
        }
    }

    /// The shot's impact, as the equations take it.
    pub fn impact(&self) -> crate::Impact {
        crate::Impact {
            velocity: self.velocity,
            obliquity: self.angle,
            projectile_density: self.projectile_density,
        }
    }
}

/// A row that could not be used, with why.
#[derive(Debug, Clone, PartialEq)]
pub struct Rejected {
    pub line: usize,
    pub id: String,
    pub reason: String,
}

/// The parsed database.
#[derive(Debug, Clone, PartialEq)]
pub struct Database {
    pub shots: Vec<Shot>,
    pub rejected: Vec<Rejected>,
}

/// The columns the Whipple file must have, with the unit its second row must name.
const COLUMNS: [(&str, &str); 16] = [
    ("source", "-"),
    ("shotID", "-"),
    ("proj_mat", "-"),
    ("proj_density", "g/cm3"),
    ("proj_diam", "cm"),
    ("angle", "deg"),
    ("velocity", "km/s"),
    ("bumper_mat", "-"),
    ("bumper_density", "g/cm3"),
    ("bumper_thick", "cm"),
    ("standoff", "cm"),
    ("wall_mat", "-"),
    ("wall_density", "g/cm3"),
    ("wall_yield", "ksi"),
    ("wall_thick", "cm"),
    ("result", "-"),
];

fn cells(line: &str) -> Vec<&str> {
    line.split(',').map(str::trim).collect()
}

impl Database {
    /// The shots of a configuration: bumper thickness, spacing and wall thickness within 5 %,
    /// wall yield within 10 %, obliquity within 0.5 deg of `angle_deg`. The tolerances absorb
    /// the database's rounding of inches and ksi to SI; they are not a similarity law.
    pub fn matching(&self, s: &crate::WhippleShield, angle_deg: Real) -> Vec<&Shot> {
        let near = |a: Real, b: Real, tol: Real| (a - b).abs() <= tol * b;
        self.shots
            .iter()
            .filter(|x| {
                near(x.bumper_thickness, s.bumper_thickness, 0.05)
                    && near(x.spacing, s.spacing, 0.05)
                    && near(x.wall_thickness, s.wall_thickness, 0.05)
                    && near(x.wall_yield, s.wall_yield, 0.10)
                    && (x.angle.to_degrees() - angle_deg).abs() <= 0.5
            })
            .collect()
    }

    /// Parses the Whipple CSV: a header row, a units row, then one shot per line.
    pub fn parse(text: &str) -> Result<Self, BleError> {
        let text = text.trim_start_matches('\u{feff}');
        let mut lines = text.lines().enumerate();
        let header = cells(
            lines
                .next()
                .ok_or(BleError::Data("empty database".into()))?
                .1,
        );
        let units = cells(
            lines
                .next()
                .ok_or(BleError::Data("database has no units row".into()))?
                .1,
        );
        for (i, h) in header.iter().enumerate() {
            if let Some(j) = header[..i].iter().position(|g| g == h) {
                return Err(BleError::Data(format!(
                    "database header names column `{h}` twice (columns {} and {})",
                    j + 1,
                    i + 1
                )));
            }
        }
        let mut col = BTreeMap::new();
        for (name, unit) in COLUMNS {
            let i = header
                .iter()
                .position(|h| *h == name)
                .ok_or_else(|| BleError::Data(format!("database header has no column `{name}`")))?;
            let got = units.get(i).copied().unwrap_or("");
            if got != unit {
                return Err(BleError::Data(format!(
                    "column `{name}` is in `{got}`; expected `{unit}`"
                )));
            }
            col.insert(name, i);
        }
        let class_col = header.iter().position(|h| *h == "perforated_class");
        let mut shots = Vec::new();
        let mut rejected = Vec::new();
        for (k, line) in lines {
            let line_no = k + 1;
            if line.trim().is_empty() {
                continue;
            }
            let c = cells(line);
            let get = |name: &str| c.get(col[name]).copied().unwrap_or("");
            let id = get("shotID").to_string();
            if c.len() != header.len() {
                rejected.push(Rejected {
                    line: line_no,
                    id,
                    reason: format!("{} cells; the header has {}", c.len(), header.len()),
                });
                continue;
            }
            match parse_shot(&c, &col, class_col, line_no) {
                Ok(s) => shots.push(s),
                Err(reason) => rejected.push(Rejected {
                    line: line_no,
                    id,
                    reason,
                }),
            }
        }
        Ok(Self { shots, rejected })
    }
}

fn parse_shot(
    c: &[&str],
    col: &BTreeMap<&str, usize>,
    class_col: Option<usize>,
    line: usize,
) -> Result<Shot, String> {
    let get = |name: &str| c.get(col[name]).copied().unwrap_or("");
    let num = |name: &str, min_exclusive: Real| -> Result<Real, String> {
        let s = get(name);
        let v: Real = s
            .parse()
            .map_err(|_| format!("`{name}` = `{s}` is not a number"))?;
        if !v.is_finite() || v <= min_exclusive {
            return Err(format!("`{name}` = {v} must be above {min_exclusive}"));
        }
        Ok(v)
    };
    let angle = {
        let s = get("angle");
        let v: Real = s
            .parse()
            .map_err(|_| format!("`angle` = `{s}` is not a number"))?;
        if !(0.0..90.0).contains(&v) {
            return Err(format!("`angle` = {v} deg is outside [0, 90)"));
        }
        v
    };
    let outcome = match get("result") {
        "P" => Outcome::Perforated,
        "NP" => Outcome::NotPerforated,
        other => return Err(format!("`result` = `{other}` is neither P nor NP")),
    };
    if let Some(i) = class_col {
        let want = if outcome == Outcome::Perforated {
            "1"
        } else {
            "0"
        };
        let got = c.get(i).copied().unwrap_or("");
        if got != want {
            return Err(format!(
                "`perforated_class` = `{got}` contradicts `result` = `{}`",
                get("result")
            ));
        }
    }
    let cm = |v: Real| v / 100.0;
    Ok(Shot {
        line,
        source: get("source").to_string(),
        id: get("shotID").to_string(),
        projectile_material: get("proj_mat").to_string(),
        projectile_density: g_cm3(num("proj_density", 0.0)?),
        diameter: cm(num("proj_diam", 0.0)?),
        angle: deg(angle),
        velocity: km_s(num("velocity", 0.0)?),
        bumper_material: get("bumper_mat").to_string(),
        bumper_density: g_cm3(num("bumper_density", 0.0)?),
        bumper_thickness: cm(num("bumper_thick", 0.0)?),
        spacing: cm(num("standoff", 0.0)?),
        wall_material: get("wall_mat").to_string(),
        wall_density: g_cm3(num("wall_density", 0.0)?),
        wall_yield: ksi(num("wall_yield", 0.0)?),
        wall_thickness: cm(num("wall_thick", 0.0)?),
        outcome,
    })
}

/// One row of the companion material table (SI).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MaterialRow {
    pub density: Real,
    pub brinell: Real,
    pub yield_strength: Real,
    pub youngs_modulus: Real,
}

impl MaterialRow {
    /// Bar (extensional) sound speed sqrt(E / rho) (m/s): 5.05 km/s for 6061-T6, against the
    /// handbook's 5.1 for the single-wall equation.
    pub fn bar_sound_speed(&self) -> Real {
        (self.youngs_modulus / self.density).sqrt()
    }
}

/// pyBLOSSUM's `material_data.csv`: density, Brinell hardness, yield and modulus by name.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct MaterialTable {
    pub rows: BTreeMap<String, MaterialRow>,
}

impl MaterialTable {
    pub fn parse(text: &str) -> Result<Self, BleError> {
        let text = text.trim_start_matches('\u{feff}');
        let mut lines = text.lines();
        let header = cells(
            lines
                .next()
                .ok_or(BleError::Data("empty material table".into()))?,
        );
        let find = |name: &str| {
            header
                .iter()
                .position(|h| *h == name)
                .ok_or_else(|| BleError::Data(format!("material table has no column `{name}`")))
        };
        let (i_name, i_rho, i_hb, i_y, i_e) = (
            find("Material")?,
            find("Density (g/ccm)")?,
            find("Hardness (HB)")?,
            find("Yield strength (Mpa)")?,
            find("Tensile modulus (Gpa)")?,
        );
        let mut rows = BTreeMap::new();
        for (k, line) in lines.enumerate() {
            let c = cells(line);
            let name = c.get(i_name).copied().unwrap_or("");
            if name.is_empty() {
                continue;
            }
            let num = |i: usize, what: &str| -> Result<Real, BleError> {
                let s = c.get(i).copied().unwrap_or("");
                s.parse::<Real>()
                    .ok()
                    .filter(|v| v.is_finite() && *v > 0.0)
                    .ok_or_else(|| {
                        BleError::Data(format!(
                            "material table line {}: `{name}` {what} = `{s}` is not a positive number",
                            k + 2
                        ))
                    })
            };
            rows.insert(
                name.to_string(),
                MaterialRow {
                    density: g_cm3(num(i_rho, "density")?),
                    brinell: num(i_hb, "hardness")?,
                    yield_strength: mpa(num(i_y, "yield")?),
                    youngs_modulus: num(i_e, "modulus")? * PA_PER_GPA,
                },
            );
        }
        Ok(Self { rows })
    }
}
