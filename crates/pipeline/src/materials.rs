//! `materials`: the material file as a table, or one material with the source of every value.

use std::collections::BTreeMap;

use ricochet_materials::{Material, MaterialLibrary, SoundSpeed};
use serde::Serialize;

use crate::error::Result;

/// One row of the listing (the `materials --json` schema).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct MaterialRow {
    pub key: String,
    pub name: String,
    pub density_g_cm3: f64,
    pub bulk_sound_speed_km_s: f64,
    pub longitudinal_sound_speed_km_s: f64,
    pub shear_sound_speed_km_s: f64,
    pub bar_sound_speed_km_s: f64,
    pub hugoniot_c0_km_s: f64,
    /// Only when one material is shown.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub provenance: Option<BTreeMap<String, ProvenanceRow>>,
}

/// Where one value of a material comes from.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ProvenanceRow {
    pub source: String,
    pub status: &'static str,
    pub note: Option<String>,
    pub citation: Option<String>,
}

fn row(m: &Material) -> MaterialRow {
    MaterialRow {
        key: m.key.clone(),
        name: m.name.clone(),
        density_g_cm3: m.density / 1e3,
        bulk_sound_speed_km_s: m.sound_speed(SoundSpeed::Bulk) / 1e3,
        longitudinal_sound_speed_km_s: m.sound_speed(SoundSpeed::Longitudinal) / 1e3,
        shear_sound_speed_km_s: m.sound_speed(SoundSpeed::Shear) / 1e3,
        bar_sound_speed_km_s: m.sound_speed(SoundSpeed::Bar) / 1e3,
        hugoniot_c0_km_s: m.eos.c0 / 1e3,
        provenance: None,
    }
}

/// Every material of the embedded file.
pub fn list() -> Result<Vec<MaterialRow>> {
    Ok(MaterialLibrary::embedded()?.materials().map(row).collect())
}

/// The listing as a text table.
pub fn list_text(rows: &[MaterialRow]) -> String {
    let mut s = format!(
        "{:<14} {:>8} {:>8} {:>8} {:>8}  name\n",
        "key", "rho", "c_bulk", "c_long", "C0"
    );
    s += &format!(
        "{:<14} {:>8} {:>8} {:>8} {:>8}\n",
        "", "g/cm3", "km/s", "km/s", "km/s"
    );
    for m in rows {
        s += &format!(
            "{:<14} {:>8.3} {:>8.3} {:>8.3} {:>8.3}  {}\n",
            m.key,
            m.density_g_cm3,
            m.bulk_sound_speed_km_s,
            m.longitudinal_sound_speed_km_s,
            m.hugoniot_c0_km_s,
            m.name
        );
    }
    s
}

/// One material with its provenance.
pub fn show(name: &str) -> Result<MaterialRow> {
    let lib = MaterialLibrary::embedded()?;
    let m = lib.get(name)?;
    let mut r = row(m);
    r.provenance = Some(
        m.provenance
            .iter()
            .map(|(k, p)| {
                (
                    k.clone(),
                    ProvenanceRow {
                        source: p.source.clone(),
                        status: p.status.name(),
                        note: p.note.clone(),
                        citation: lib.reference(&p.source).map(str::to_string),
                    },
                )
            })
            .collect(),
    );
    Ok(r)
}

/// One material's provenance as text.
pub fn show_text(r: &MaterialRow) -> String {
    let mut s = format!("{} ({})\n", r.key, r.name);
    for (k, p) in r.provenance.iter().flatten() {
        s += &format!(
            "  {k:<36} {:<10} {:<22} {}\n",
            p.status,
            p.source,
            p.note.as_deref().unwrap_or("")
        );
    }
    s
}
