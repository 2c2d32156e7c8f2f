//! Resolving what a user names into the libraries' inputs: materials and sound speeds,
//! coefficient sets, lattice files (or the embedded paper lattice), value lists.

use ricochet_lattice::{Lattice, LatticeFile};
use ricochet_materials::{MaterialLibrary, SoundSpeed};
use ricochet_units::{km_s, Real};

use crate::error::{message, Context, Result};
pub use ricochet_scene::input::{
    lattice_file, read_text, set_max_input_bytes, BUILTIN_LATTICE, MAX_VELOCITY_KM_S,
};

/// The one parser of a sound-speed definition; `field` is how the user wrote it (a flag or a
/// JSON field), so the error names it.
pub fn sound_speed_definition(field: &str, text: &str) -> Result<SoundSpeed> {
    SoundSpeed::parse(text).ok_or_else(|| {
        message(format!(
            "{field} = `{text}` is not one of {}",
            SoundSpeed::ALL.map(|d| d.name()).join(", ")
        ))
    })
}

/// The sound speed C (m/s) and the name of its definition: the explicit value (km/s) when
/// given, else the material's speed of that definition. `fields` name the explicit value and
/// the definition as the user wrote them (flags, or a request file's JSON fields).
pub fn sound_speed(
    lib: &MaterialLibrary,
    material: &str,
    explicit_km_s: Option<Real>,
    fields: (&str, &str),
    definition: &str,
) -> Result<(Real, String)> {
    if let Some(c) = explicit_km_s {
        if !(c.is_finite() && c > 0.0) {
            return Err(message(format!(
                "{} = {c} km/s is outside the allowed range (0, inf) km/s",
                fields.0
            )));
        }
        return Ok((km_s(c), "explicit".into()));
    }
    let def = sound_speed_definition(fields.1, definition)?;
    let m = lib.get(material)?;
    Ok((m.sound_speed(def), def.name().into()))
}

/// `Ok` when `v` is finite and positive, else an error naming the flag (with its dashes) and
/// the range in `unit`.
pub fn positive(flag: &str, v: Real, unit: &str) -> Result<()> {
    if !(v.is_finite() && v > 0.0) {
        return Err(message(format!(
            "{flag} = {v} {unit} is outside the allowed range (0, inf) {unit}"
        )));
    }
    Ok(())
}

/// The largest plate thickness, spacing or projectile size any input may name (mm).
pub const MAX_LENGTH_MM: Real = 1000.0;

/// `Ok` when `v` lies in (0, max], else an error naming the flag, value and range.
pub fn bounded(flag: &str, v: Real, max: Real, unit: &str) -> Result<()> {
    if !(v.is_finite() && v > 0.0 && v <= max) {
        return Err(message(format!(
            "{flag} = {v} {unit} is outside the allowed range (0, {max}] {unit}"
        )));
    }
    Ok(())
}

/// A validated lattice from its file, materials checked against `lib`; `name` for messages.
pub fn lattice(file: &LatticeFile, lib: &MaterialLibrary, name: &str) -> Result<Lattice> {
    Lattice::from_file(file, lib).context(format!("lattice {name}"))
}

/// Parses FROM:TO:STEP (inclusive, to round-off) or a comma list of numbers in `unit`, for the
/// flag `--{flag}`. The count is computed in floating point and bounded before anything is
/// built, so no step is too small to refuse.
pub fn values(flag: &str, text: &str, unit: &str) -> Result<Vec<Real>> {
    const MAX: Real = 100_000.0;
    let bad = || {
        message(format!(
            "--{flag} = `{text}` is not FROM:TO:STEP or a comma list of numbers in {unit}"
        ))
    };
    let parts: Vec<&str> = text.split(':').collect();
    let v = if parts.len() == 3 {
        let n: Vec<Real> = parts
            .iter()
            .map(|p| p.trim().parse::<Real>())
            .collect::<std::result::Result<_, _>>()
            .map_err(|_| bad())?;
        let (a, b, step) = (n[0], n[1], n[2]);
        if !(a.is_finite() && b.is_finite() && step.is_finite() && step > 0.0 && b >= a) {
            return Err(message(format!(
                "--{flag} = `{text}`: need FROM <= TO and STEP > 0 ({unit})"
            )));
        }
        let count = ((b - a) / step + 1e-9).floor() + 1.0;
        if count.is_nan() || count > MAX {
            return Err(message(format!(
                "--{flag} = `{text}` gives {count:.3e} values; at most 100000"
            )));
        }
        (0..count as usize).map(|i| a + step * i as Real).collect()
    } else if parts.len() == 1 {
        text.split(',')
            .map(|p| p.trim().parse::<Real>())
            .collect::<std::result::Result<Vec<_>, _>>()
            .map_err(|_| bad())?
    } else {
        return Err(bad());
    };
    if v.is_empty() || v.iter().any(|x| !x.is_finite()) {
        return Err(bad());
    }
    Ok(v)
}

/// A user's materials file (`--materials FILE`: the schema of data/materials.json): read under
/// the input-size limit and validated field by field as merged over the embedded library, for
/// a scene or a run to carry (the run merges it again; a kept run is tied to its values).
pub fn material_file(path: &std::path::Path) -> Result<crate::scene::MaterialFile> {
    let text = read_text(path, "materials file")?;
    let origin = path.display().to_string();
    MaterialLibrary::embedded()?
        .with_file(&text, &origin)
        .context("--materials")?;
    let file: serde_json::Value =
        serde_json::from_str(&text).map_err(|e| message(format!("--materials {origin}: {e}")))?;
    Ok(crate::scene::MaterialFile { origin, file })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn value_lists_are_counted_before_they_are_built() {
        assert_eq!(values("a", "0:1:0.5", "deg").unwrap(), [0.0, 0.5, 1.0]);
        assert_eq!(values("a", "1, 2", "deg").unwrap(), [1.0, 2.0]);
        for bad in ["0:75:1e-300", "0:1e300:1", "-30:30:1e-300"] {
            let e = values("angles", bad, "deg").unwrap_err().to_string();
            assert!(
                e.contains("--angles") && e.contains("at most 100000"),
                "{e}"
            );
        }
        assert!(values("a", "0:75:0", "deg").is_err());
        assert!(values("a", "x", "deg").is_err());
    }
}
