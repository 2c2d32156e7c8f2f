//! VTU frames (VTK's XML unstructured grid, appended raw binary or ASCII) and the PVD index
//! that ParaView opens.

use std::fmt::Write as _;

use ricochet_units::Real;

use crate::sim::Simulation;

/// How a frame's arrays are written: VTK's appended raw binary (the default: a 3-D lattice
/// frame has hundreds of thousands of particles) or ASCII (readable, for small runs and diffs).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum FrameEncoding {
    #[default]
    Binary,
    Ascii,
}

/// One array of a frame: its name, components and values (component-fastest).
struct Array<'a> {
    name: &'a str,
    vtk_type: &'static str,
    components: usize,
    values: Values,
}

enum Values {
    F64(Vec<Real>),
    I64(Vec<i64>),
    U8(Vec<u8>),
}

impl Values {
    fn len_bytes(&self) -> usize {
        match self {
            Values::F64(v) => v.len() * 8,
            Values::I64(v) => v.len() * 8,
            Values::U8(v) => v.len(),
        }
    }
    fn append_le(&self, out: &mut Vec<u8>) {
        match self {
            Values::F64(v) => v
                .iter()
                .for_each(|x| out.extend_from_slice(&x.to_le_bytes())),
            Values::I64(v) => v
                .iter()
                .for_each(|x| out.extend_from_slice(&x.to_le_bytes())),
            Values::U8(v) => out.extend_from_slice(v),
        }
    }
    fn ascii(&self, out: &mut Vec<u8>) {
        let mut s = String::new();
        match self {
            Values::F64(v) => v.iter().for_each(|x| {
                let _ = write!(s, "{x:e} ");
            }),
            Values::I64(v) => v.iter().for_each(|x| {
                let _ = write!(s, "{x} ");
            }),
            Values::U8(v) => v.iter().for_each(|x| {
                let _ = write!(s, "{x} ");
            }),
        }
        s.push('\n');
        out.extend_from_slice(s.as_bytes());
    }
}

/// One frame as VTK XML unstructured grid (ASCII): the particles as vertices with velocity,
/// pressure, density, damage, plastic strain, body id and particle id.
pub fn vtu<const D: usize>(sim: &Simulation<D>) -> String {
    String::from_utf8(vtu_bytes(sim, &[], FrameEncoding::Ascii)).unwrap_or_default()
}

/// One frame as VTK XML unstructured grid, with `extra` per-particle fields (name, one value
/// per particle) after the solver's own, in `encoding`. Binary frames use the appended raw
/// encoding with 64-bit block headers, as ParaView and VTK's reader read it.
pub fn vtu_bytes<const D: usize>(
    sim: &Simulation<D>,
    extra: &[(String, Vec<Real>)],
    encoding: FrameEncoding,
) -> Vec<u8> {
    let p = &sim.particles;
    let n = p.len();
    let vec3 = |a: &[[Real; D]]| {
        Values::F64(
            a.iter()
                .flat_map(|x| (0..3).map(move |k| if k < D { x[k] } else { 0.0 }))
                .collect(),
        )
    };
    let f = |name, vals: Vec<Real>| Array {
        name,
        vtk_type: "Float64",
        components: 1,
        values: Values::F64(vals),
    };
    let points = Array {
        name: "points",
        vtk_type: "Float64",
        components: 3,
        values: vec3(&p.x),
    };
    let cells = [
        Array {
            name: "connectivity",
            vtk_type: "Int64",
            components: 1,
            values: Values::I64((0..n as i64).collect()),
        },
        Array {
            name: "offsets",
            vtk_type: "Int64",
            components: 1,
            values: Values::I64((1..=n as i64).collect()),
        },
        Array {
            name: "types",
            vtk_type: "UInt8",
            components: 1,
            values: Values::U8(vec![1; n]),
        },
    ];
    let mut data = vec![
        Array {
            name: "velocity_m_s",
            vtk_type: "Float64",
            components: 3,
            values: vec3(&p.v),
        },
        f("pressure_pa", sim.p.clone()),
        f("density_kg_m3", p.rho.clone()),
        f("damage", p.damage.clone()),
        f("plastic_strain", p.eps_p.clone()),
        f("body", p.body.iter().map(|&b| b as Real).collect()),
        f("id", p.id.iter().map(|&b| b as Real).collect()),
    ];
    for (name, v) in extra {
        data.push(f(name, v.clone()));
    }
    let binary = encoding == FrameEncoding::Binary;
    let mut head = String::with_capacity(4096);
    head.push_str("<?xml version=\"1.0\"?>\n<VTKFile type=\"UnstructuredGrid\" version=\"1.0\" byte_order=\"LittleEndian\" header_type=\"UInt64\">\n<UnstructuredGrid>\n");
    let _ = writeln!(head, "<Piece NumberOfPoints=\"{n}\" NumberOfCells=\"{n}\">");
    let mut body: Vec<u8> = Vec::new();
    let mut offset = 0usize;
    let mut blobs: Vec<&Array> = Vec::new();
    let mut emit = |head: &mut String, a: &Array| {
        let comps = if a.components > 1 {
            format!(" NumberOfComponents=\"{}\"", a.components)
        } else {
            String::new()
        };
        if binary {
            let _ = writeln!(
                head,
                "<DataArray type=\"{}\" Name=\"{}\"{comps} format=\"appended\" offset=\"{offset}\"/>",
                a.vtk_type, a.name
            );
            offset += 8 + a.values.len_bytes();
        } else {
            let _ = writeln!(
                head,
                "<DataArray type=\"{}\" Name=\"{}\"{comps} format=\"ascii\">",
                a.vtk_type, a.name
            );
            let mut v = Vec::new();
            a.values.ascii(&mut v);
            head.push_str(&String::from_utf8_lossy(&v));
            head.push_str("</DataArray>\n");
        }
    };
    head.push_str("<Points>\n");
    emit(&mut head, &points);
    head.push_str("</Points>\n<Cells>\n");
    for a in &cells {
        emit(&mut head, a);
    }
    head.push_str("</Cells>\n<PointData>\n");
    for a in &data {
        emit(&mut head, a);
    }
    head.push_str("</PointData>\n</Piece>\n</UnstructuredGrid>\n");
    blobs.push(&points);
    blobs.extend(cells.iter());
    blobs.extend(data.iter());
    let mut out = head.into_bytes();
    if binary {
        out.extend_from_slice(b"<AppendedData encoding=\"raw\">\n_");
        for a in blobs {
            body.extend_from_slice(&(a.values.len_bytes() as u64).to_le_bytes());
            a.values.append_le(&mut body);
        }
        out.append(&mut body);
        out.extend_from_slice(b"\n</AppendedData>\n");
    }
    out.extend_from_slice(b"</VTKFile>\n");
    out
}

/// The PVD index of `frames` (time in s, file name relative to the index).
pub fn pvd(frames: &[(Real, String)]) -> String {
    let mut s = String::from(
        "<?xml version=\"1.0\"?>\n<VTKFile type=\"Collection\" version=\"0.1\">\n<Collection>\n",
    );
    for (t, f) in frames {
        let _ = writeln!(s, "<DataSet timestep=\"{t:e}\" part=\"0\" file=\"{f}\"/>");
    }
    s.push_str("</Collection>\n</VTKFile>\n");
    s
}
