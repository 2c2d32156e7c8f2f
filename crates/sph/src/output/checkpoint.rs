//! Checkpoints: the whole state with the run's inputs and a checksum, written atomically, read
//! back so a continued run restarts bit for bit; a file of another build, dimension or run is
//! refused with the reason.

use std::io::Read;
use std::path::Path;

use ricochet_units::Real;

use super::{io, write_atomic};
use crate::setup::{BodyId, MaterialId, ParticleInit};
use crate::sim::{Particles, Simulation};
use crate::SphError;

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
