//! Run output: VTU frames with a PVD index for ParaView, a CSV energy and momentum history per
//! body, and checkpoints that a continued run restarts from bit for bit. Every file is written
//! to a temporary name and renamed, so an interrupted run never leaves a torn file.

use std::fmt::Write as _;
use std::io::Read;
use std::path::Path;

use ricochet_units::Real;

use crate::setup::{BodyId, MaterialId, ParticleInit};
use crate::sim::{Particles, Simulation};
use crate::SphError;

fn io(path: &Path, e: std::io::Error) -> SphError {
    SphError::Io {
        path: path.display().to_string(),
        message: e.to_string(),
    }
}

/// Writes `bytes` to `path` through the one atomic writer (ricochet-io).
pub fn write_atomic(path: &Path, bytes: &[u8]) -> Result<(), SphError> {
    ricochet_io::write_atomic(path, bytes).map_err(|e| SphError::Io {
        path: e.path.display().to_string(),
        message: e.message,
    })
}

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

/// The CSV header of the history: time in us, then per body kinetic, internal and total energy
/// (J) and momentum (kg m/s per component).
pub fn history_header<const D: usize>(bodies: usize) -> String {
    let mut s = String::from("time_us");
    for b in 0..bodies {
        let _ = write!(s, ",kinetic_j_body{b},internal_j_body{b},total_j_body{b}");
        for k in 0..D {
            let _ = write!(s, ",momentum_kg_m_s_{}_body{b}", ["x", "y", "z"][k]);
        }
    }
    s.push('\n');
    s
}

/// One CSV history row for the current state.
pub fn history_row<const D: usize>(sim: &Simulation<D>, bodies: usize) -> String {
    let p = &sim.particles;
    let mut kin = vec![0.0; bodies];
    let mut int = vec![0.0; bodies];
    let mut mom = vec![[0.0; D]; bodies];
    for i in 0..p.len() {
        let b = (p.body[i] as usize).min(bodies.saturating_sub(1));
        let v2: Real = p.v[i].iter().map(|c| c * c).sum();
        kin[b] += 0.5 * p.mass[i] * v2;
        int[b] += p.mass[i] * p.e[i];
        for k in 0..D {
            mom[b][k] += p.mass[i] * p.v[i][k];
        }
    }
    let mut s = format!("{:e}", sim.time * 1e6);
    for b in 0..bodies {
        let _ = write!(s, ",{:e},{:e},{:e}", kin[b], int[b], kin[b] + int[b]);
        for k in 0..D {
            let _ = write!(s, ",{:e}", mom[b][k]);
        }
    }
    s.push('\n');
    s
}

const MAGIC: &[u8; 8] = b"RICSPH07";

/// FNV-1a over the checkpoint's bytes: a flipped byte anywhere is refused on reading.
fn checksum(bytes: &[u8]) -> u64 {
    bytes.iter().fold(0xcbf2_9ce4_8422_2325, |h, &b| {
        (h ^ b as u64).wrapping_mul(0x0000_0100_0000_01b3)
    })
}

fn put(buf: &mut Vec<u8>, v: Real) {
    buf.extend_from_slice(&v.to_le_bytes());
}

/// The particle state, clock and counters as bytes: a checkpoint (materials and options are the
/// caller's, given again on restart). `inputs` is the caller's record of what the run was made
/// from (the pipeline writes its study as JSON), handed back by [`read_checkpoint`] so a
/// restart with other inputs can be refused. The last 8 bytes are a checksum of the rest.
pub fn checkpoint<const D: usize>(sim: &Simulation<D>, inputs: &str) -> Vec<u8> {
    let p = &sim.particles;
    let n = p.len();
    let mut b = Vec::with_capacity(80 + inputs.len() + n * (8 * (6 * D + 8 + D * D) + 8));
    b.extend_from_slice(MAGIC);
    b.extend_from_slice(&(inputs.len() as u64).to_le_bytes());
    b.extend_from_slice(inputs.as_bytes());
    b.extend_from_slice(&(D as u64).to_le_bytes());
    b.extend_from_slice(&(n as u64).to_le_bytes());
    put(&mut b, sim.time);
    b.extend_from_slice(&sim.steps.to_le_bytes());
    put(&mut b, sim.dt_range.0);
    put(&mut b, sim.dt_range.1);
    for i in 0..n {
        for k in 0..D {
            put(&mut b, p.x[i][k]);
            put(&mut b, p.v[i][k]);
        }
        for v in [p.mass[i], p.rho[i], p.e[i], p.h[i], p.eps_p[i], p.damage[i]] {
            put(&mut b, v);
        }
        for row in &p.s[i] {
            for &v in row {
                put(&mut b, v);
            }
        }
        b.extend_from_slice(&p.body[i].to_le_bytes());
        b.extend_from_slice(&p.material[i].to_le_bytes());
        b.push(p.fixed[i] as u8);
        b.extend_from_slice(&p.id[i].to_le_bytes());
    }
    // The neighbour list's build state and the lagged Balsara factors, so that the continued
    // run sums in the same order as the uninterrupted one.
    let (support, x_at_build, balsara) = sim.resume_state();
    b.extend_from_slice(&sim.list_builds.to_le_bytes());
    b.extend_from_slice(&sim.evaluations.to_le_bytes());
    put(&mut b, support);
    let (skin, evaluations_at_build) = sim.skin_state();
    put(&mut b, skin);
    b.extend_from_slice(&evaluations_at_build.to_le_bytes());
    b.extend_from_slice(&(x_at_build.len() as u64).to_le_bytes());
    for x in x_at_build {
        for &c in x {
            put(&mut b, c);
        }
    }
    b.extend_from_slice(&(balsara.len() as u64).to_le_bytes());
    for &f in balsara {
        put(&mut b, f);
    }
    // The leapfrog's rates for the next step's first kick (four empty blocks otherwise).
    let empty = crate::sim::Rates::<D>::default();
    let r = sim.cached_rates().unwrap_or(&empty);
    b.extend_from_slice(&(r.sums.acc.len() as u64).to_le_bytes());
    for a in &r.sums.acc {
        for &c in &a.a {
            put(&mut b, c);
        }
        for v in [a.drho, a.de, a.mu_max, a.neighbours as Real] {
            put(&mut b, v);
        }
    }
    b.extend_from_slice(&(r.sums.xsph.len() as u64).to_le_bytes());
    for x in &r.sums.xsph {
        for &c in x {
            put(&mut b, c);
        }
    }
    b.extend_from_slice(&(r.ds.len() as u64).to_le_bytes());
    for t in &r.ds {
        for row in t {
            for &c in row {
                put(&mut b, c);
            }
        }
    }
    b.extend_from_slice(&(r.strain_rate.len() as u64).to_le_bytes());
    for &v in &r.strain_rate {
        put(&mut b, v);
    }
    // Who sleeps (sleeping particles), after whether sleeping has started and the wake grid's
    // cell.
    let (started, cell, asleep) = sim.sleep_state();
    b.push(started as u8);
    put(&mut b, cell);
    b.extend_from_slice(&sim.slept.to_le_bytes());
    b.extend_from_slice(&(asleep.len() as u64).to_le_bytes());
    b.extend(asleep.iter().map(|&a| a as u8));
    let sum = checksum(&b);
    b.extend_from_slice(&sum.to_le_bytes());
    b
}

/// Writes a checkpoint file.
pub fn write_checkpoint<const D: usize>(
    sim: &Simulation<D>,
    inputs: &str,
    path: &Path,
) -> Result<(), SphError> {
    write_atomic(path, &checkpoint(sim, inputs))
}

struct Reader<'a> {
    b: &'a [u8],
    at: usize,
}

impl Reader<'_> {
    fn take(&mut self, n: usize) -> Result<&[u8], SphError> {
        let s = self
            .b
            .get(self.at..self.at + n)
            .ok_or_else(|| crate::input("checkpoint", "truncated", "a complete checkpoint"))?;
        self.at += n;
        Ok(s)
    }
    fn f(&mut self) -> Result<Real, SphError> {
        Ok(Real::from_le_bytes(
            self.take(8)?.try_into().unwrap_or([0; 8]),
        ))
    }
    fn u64(&mut self) -> Result<u64, SphError> {
        Ok(u64::from_le_bytes(
            self.take(8)?.try_into().unwrap_or([0; 8]),
        ))
    }
    /// A block of either none or one value per particle, after its count.
    fn per_particle<T>(
        &mut self,
        field: &str,
        n: usize,
        mut read: impl FnMut(&mut Self) -> Result<T, SphError>,
    ) -> Result<Vec<T>, SphError> {
        let count = self.u64()? as usize;
        if count != 0 && count != n {
            return Err(crate::input(
                field,
                count,
                &format!("0 or the particle count {n}"),
            ));
        }
        (0..count).map(|_| read(self)).collect()
    }
    fn u16(&mut self) -> Result<u16, SphError> {
        Ok(u16::from_le_bytes(
            self.take(2)?.try_into().unwrap_or([0; 2]),
        ))
    }
}

/// Restores a checkpoint into `sim` (same dimension, materials and options as the run that
/// wrote it): particles, clock, counters, and the pressures and sound speeds of that state.
/// Returns the inputs the run recorded.
pub fn restore<const D: usize>(sim: &mut Simulation<D>, bytes: &[u8]) -> Result<String, SphError> {
    if bytes.len() < 16 || &bytes[..8] != MAGIC {
        return Err(crate::input(
            "checkpoint",
            "not a version-7 checkpoint",
            "a Ricochet SPH checkpoint (RICSPH07)",
        ));
    }
    let (body, sum) = bytes.split_at(bytes.len() - 8);
    if checksum(body).to_le_bytes() != sum {
        return Err(crate::input(
            "checkpoint",
            "a checksum mismatch (the file is corrupted or truncated)",
            "an intact checkpoint",
        ));
    }
    let bytes = body;
    let mut r = Reader { b: bytes, at: 8 };
    let len = r.u64()? as usize;
    let inputs = String::from_utf8(r.take(len)?.to_vec())
        .map_err(|_| crate::input("checkpoint inputs", "not UTF-8", "text"))?;
    let dim = r.u64()? as usize;
    if dim != D {
        return Err(crate::input("checkpoint dimension", dim, &format!("{D}")));
    }
    let n = r.u64()? as usize;
    let time = r.f()?;
    let steps = r.u64()?;
    let dt_range = (r.f()?, r.f()?);
    let mut p = Particles::<D>::default();
    for _ in 0..n {
        let (mut x, mut v) = ([0.0; D], [0.0; D]);
        for k in 0..D {
            x[k] = r.f()?;
            v[k] = r.f()?;
        }
        let (mass, rho, e, h, eps_p, damage) = (r.f()?, r.f()?, r.f()?, r.f()?, r.f()?, r.f()?);
        let mut s = [[0.0; D]; D];
        for row in s.iter_mut() {
            for c in row.iter_mut() {
                *c = r.f()?;
            }
        }
        let (body, material) = (r.u16()?, r.u16()?);
        let fixed = r.take(1)?[0] != 0;
        let id = u32::from_le_bytes(r.take(4)?.try_into().unwrap_or([0; 4]));
        p.add(ParticleInit {
            x,
            v,
            mass,
            rho,
            e,
            h,
            body: BodyId(body),
            material: MaterialId(material),
        });
        let last = p.len() - 1;
        p.id[last] = id;
        p.s[last] = s;
        p.eps_p[last] = eps_p;
        p.damage[last] = damage;
        p.fixed[last] = fixed;
    }
    let (list_builds, evaluations) = (r.u64()?, r.u64()?);
    let support = r.f()?;
    let (skin, evaluations_at_build) = (r.f()?, r.u64()?);
    let x_at_build = r.per_particle("checkpoint list positions", n, |r| {
        let mut x = [0.0; D];
        for c in x.iter_mut() {
            *c = r.f()?;
        }
        Ok(x)
    })?;
    let balsara = r.per_particle("checkpoint Balsara factors", n, |r| r.f())?;
    let mut cached = crate::sim::Rates::<D>::default();
    cached.sums.acc = r.per_particle("checkpoint cached accelerations", n, |r| {
        let mut a = crate::forces::Acc::<D>::default();
        for c in a.a.iter_mut() {
            *c = r.f()?;
        }
        (a.drho, a.de, a.mu_max) = (r.f()?, r.f()?, r.f()?);
        a.neighbours = r.f()? as u32;
        Ok(a)
    })?;
    cached.sums.xsph = r.per_particle("checkpoint cached XSPH sums", n, |r| {
        let mut x = [0.0; D];
        for c in x.iter_mut() {
            *c = r.f()?;
        }
        Ok(x)
    })?;
    cached.ds = r.per_particle("checkpoint cached deviator rates", n, |r| {
        let mut t = [[0.0; D]; D];
        for row in t.iter_mut() {
            for c in row.iter_mut() {
                *c = r.f()?;
            }
        }
        Ok(t)
    })?;
    cached.strain_rate = r.per_particle("checkpoint cached strain rates", n, |r| r.f())?;
    let started = r.take(1)?[0] != 0;
    let cell = r.f()?;
    let slept = r.u64()?;
    let asleep = r.per_particle("checkpoint sleep mask", n, |r| Ok(r.take(1)?[0] != 0))?;
    if r.at != bytes.len() {
        return Err(crate::input(
            "checkpoint",
            format!("{} bytes after the end", bytes.len() - r.at),
            "a checkpoint and nothing else",
        ));
    }
    if p.material
        .iter()
        .any(|&m| m as usize >= sim.materials.len())
    {
        return Err(crate::input(
            "checkpoint material",
            "out of range",
            "the materials of the run that wrote it",
        ));
    }
    sim.particles = p;
    sim.time = time;
    sim.steps = steps;
    sim.dt_range = dt_range;
    sim.p = vec![0.0; n];
    sim.c = vec![0.0; n];
    sim.list_builds = list_builds;
    sim.evaluations = evaluations;
    let balsara = if balsara.is_empty() {
        vec![1.0; n]
    } else {
        balsara
    };
    sim.set_resume_state(support, x_at_build, balsara);
    sim.set_skin_state(skin, evaluations_at_build);
    sim.set_sleep_state(started, cell, asleep);
    sim.slept = slept;
    // The state's pressures, as the run that wrote it had them after its last step (frames
    // written before the next step show them).
    sim.refresh_pressure();
    if !cached.sums.acc.is_empty() {
        cached.xsph_eps = sim.options.xsph.unwrap_or(0.0);
        sim.set_cached_rates(cached);
    }
    Ok(inputs)
}

/// Reads a checkpoint file into `sim`.
pub fn read_checkpoint<const D: usize>(
    sim: &mut Simulation<D>,
    path: &Path,
) -> Result<String, SphError> {
    let mut bytes = Vec::new();
    std::fs::File::open(path)
        .and_then(|mut f| f.read_to_end(&mut bytes))
        .map_err(|e| io(path, e))?;
    restore(sim, &bytes)
}
