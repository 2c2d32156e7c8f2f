//! Reads the frames that `output::vtu_bytes` writes (VTK XML unstructured grid, appended raw
//! binary with 64-bit block headers, or ASCII) back into named Float64 arrays, for figures
//! drawn after a run (snapshots). It reads Ricochet's own frames, not VTK files in general:
//! Float64 arrays only (the cells' Int64/UInt8 arrays are skipped) and no compression.

use std::collections::BTreeMap;
use std::path::Path;

use ricochet_units::Real;

use crate::SphError;

/// One frame: the particles' points (x, y, z; m) and the per-particle Float64 arrays by name
/// (component-fastest: `velocity_m_s` has three values per particle).
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Frame {
    pub points: Vec<[Real; 3]>,
    pub arrays: BTreeMap<String, Vec<Real>>,
}

impl Frame {
    /// A scalar array, or `None` when the frame lacks it.
    pub fn scalar(&self, name: &str) -> Option<&[Real]> {
        self.arrays
            .get(name)
            .map(|v| v.as_slice())
            .filter(|v| v.len() == self.points.len())
    }

    /// A three-component array as vectors.
    pub fn vector(&self, name: &str) -> Option<Vec<[Real; 3]>> {
        let v = self.arrays.get(name)?;
        (v.len() == 3 * self.points.len())
            .then(|| v.chunks_exact(3).map(|c| [c[0], c[1], c[2]]).collect())
    }
}

fn bad(path: &str, message: impl Into<String>) -> SphError {
    SphError::Io {
        path: path.into(),
        message: message.into(),
    }
}

/// The value of `key="..."` in an XML tag.
fn attr<'a>(tag: &'a str, key: &str) -> Option<&'a str> {
    let at = tag.find(&format!(" {key}=\""))? + key.len() + 3;
    let end = tag[at..].find('"')?;
    Some(&tag[at..at + end])
}

/// Reads a frame file.
pub fn read_frame(path: &Path) -> Result<Frame, SphError> {
    let bytes = std::fs::read(path).map_err(|e| bad(&path.display().to_string(), e.to_string()))?;
    parse_frame(&bytes, &path.display().to_string())
}

/// Parses a frame's bytes; `name` is used in errors.
pub fn parse_frame(bytes: &[u8], name: &str) -> Result<Frame, SphError> {
    // The XML head ends where the appended block starts (or at the end for ASCII frames).
    let marker = b"<AppendedData encoding=\"raw\">";
    let split = bytes
        .windows(marker.len())
        .position(|w| w == marker)
        .unwrap_or(bytes.len());
    let head =
        std::str::from_utf8(&bytes[..split]).map_err(|_| bad(name, "the XML head is not UTF-8"))?;
    let blob = if split < bytes.len() {
        let rest = &bytes[split + marker.len()..];
        let start = rest
            .iter()
            .position(|&b| b == b'_')
            .ok_or_else(|| bad(name, "appended data without its `_` marker"))?;
        &rest[start + 1..]
    } else {
        &[][..]
    };
    let n: usize = head
        .find("<Piece ")
        .and_then(|i| attr(&head[i..], "NumberOfPoints"))
        .and_then(|v| v.parse().ok())
        .ok_or_else(|| bad(name, "no <Piece NumberOfPoints=...>"))?;
    let mut frame = Frame::default();
    let mut rest = head;
    while let Some(i) = rest.find("<DataArray ") {
        let tag_end = rest[i..]
            .find('>')
            .ok_or_else(|| bad(name, "unterminated <DataArray>"))?;
        let tag = &rest[i..i + tag_end + 1];
        let after = &rest[i + tag_end + 1..];
        rest = after;
        let array = attr(tag, "Name").unwrap_or("");
        if attr(tag, "type") != Some("Float64") {
            continue;
        }
        let comps: usize = attr(tag, "NumberOfComponents")
            .map_or(Ok(1), |c| c.parse())
            .map_err(|_| bad(name, format!("array `{array}`: bad NumberOfComponents")))?;
        let values: Vec<Real> = match attr(tag, "format") {
            Some("appended") => {
                let off: usize = attr(tag, "offset")
                    .and_then(|o| o.parse().ok())
                    .ok_or_else(|| bad(name, format!("array `{array}`: no offset")))?;
                let len = blob
                    .get(off..off + 8)
                    .map(|h| u64::from_le_bytes(h.try_into().unwrap_or([0; 8])) as usize)
                    .ok_or_else(|| {
                        bad(
                            name,
                            format!("array `{array}`: offset {off} beyond the data"),
                        )
                    })?;
                let data = blob.get(off + 8..off + 8 + len).ok_or_else(|| {
                    bad(name, format!("array `{array}`: truncated ({len} bytes)"))
                })?;
                data.chunks_exact(8)
                    .map(|c| Real::from_le_bytes(c.try_into().unwrap_or([0; 8])))
                    .collect()
            }
            Some("ascii") => {
                let end = after
                    .find("</DataArray>")
                    .ok_or_else(|| bad(name, format!("array `{array}`: unterminated")))?;
                after[..end]
                    .split_ascii_whitespace()
                    .map(|t| t.parse::<Real>())
                    .collect::<Result<_, _>>()
                    .map_err(|_| bad(name, format!("array `{array}`: a value is not a number")))?
            }
            other => {
                return Err(bad(
                    name,
                    format!(
                        "array `{array}`: format {other:?} (Ricochet writes appended or ascii)"
                    ),
                ))
            }
        };
        if values.len() != n * comps {
            return Err(bad(
                name,
                format!(
                    "array `{array}`: {} values for {n} points of {comps} components",
                    values.len()
                ),
            ));
        }
        if array == "points" {
            frame.points = values.chunks_exact(3).map(|c| [c[0], c[1], c[2]]).collect();
        } else {
            frame.arrays.insert(array.to_string(), values);
        }
    }
    if frame.points.len() != n {
        return Err(bad(name, "no points array"));
    }
    Ok(frame)
}

/// The frames of a PVD index: (time in s, file path resolved against the index's folder).
pub fn read_pvd(path: &Path) -> Result<Vec<(Real, std::path::PathBuf)>, SphError> {
    let p = path.display().to_string();
    let text = std::fs::read_to_string(path).map_err(|e| bad(&p, e.to_string()))?;
    let dir = path.parent().unwrap_or(Path::new("."));
    let mut out = Vec::new();
    for tag in text.split("<DataSet ").skip(1) {
        let tag = format!(" {tag}");
        let t: Real = attr(&tag, "timestep")
            .and_then(|t| t.parse().ok())
            .ok_or_else(|| bad(&p, "a DataSet without a timestep"))?;
        let f = attr(&tag, "file").ok_or_else(|| bad(&p, "a DataSet without a file"))?;
        out.push((t, dir.join(f)));
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::output::{vtu_bytes, FrameEncoding};

    /// A frame read back holds the values written, bit for bit, in both encodings.
    #[test]
    fn frames_read_back_as_written() {
        let mut sim = crate::fixtures::block::<2>(4, true).unwrap();
        for (i, v) in sim.particles.v.iter_mut().enumerate() {
            *v = [0.1 * i as Real, -3.0 - i as Real];
        }
        let extra = vec![("cloud".to_string(), (0..16).map(|i| i as Real).collect())];
        for enc in [FrameEncoding::Binary, FrameEncoding::Ascii] {
            let f = parse_frame(&vtu_bytes(&sim, &extra, enc), "t").unwrap();
            assert_eq!(f.points.len(), sim.particles.len());
            for (p, x) in f.points.iter().zip(&sim.particles.x) {
                assert_eq!([p[0], p[1], p[2]], [x[0], x[1], 0.0]);
            }
            let v = f.vector("velocity_m_s").unwrap();
            assert_eq!(v[5], [0.5, -8.0, 0.0]);
            assert_eq!(f.scalar("density_kg_m3").unwrap(), &sim.particles.rho[..]);
            assert_eq!(f.scalar("cloud").unwrap()[7], 7.0);
            assert!(f.scalar("nothing").is_none());
        }
        let b = vtu_bytes(&sim, &[], FrameEncoding::Binary);
        assert!(parse_frame(&b[..b.len() - 200], "cut").is_err());
        assert!(parse_frame(b"garbage", "g").is_err());
    }
}
