//! One trace: the tree of debris rays from one impact point and incidence direction.
//!
//! The incident ray hits the bumper; every plate hit spawns a transmitted child from the exit
//! side and, when the regime says so, a ricochet child from the entry side, with directions by
//! the trajectory equations rotated in the plane of incidence (the plane of the ray and the
//! plate normal), so any out-of-plane component is kept. Rays that reach the rear wall stop
//! there and are scored; rays that leave the structure, fall below the energy threshold or go
//! deeper than the depth limit are not followed, and the output says how many and how much
//! energy they carried.

use ricochet_lattice::Role;
use ricochet_schonberg::{
    trajectory_angles, CoefficientSet, Impact, Regime, Warnings, RICOCHET_ONSET_DEG,
    TRANSMISSION_CUTOFF_DEG,
};
use ricochet_units::{Real, Vec3};

use crate::model::{DebrisModel, ImpactContext};
use crate::scene::{CastBuffer, Scene};
use crate::RaytraceError;

/// What a segment is.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum SegmentKind {
    Incident,
    Transmitted,
    Ricochet,
}

impl SegmentKind {
    pub fn name(self) -> &'static str {
        match self {
            SegmentKind::Incident => "incident",
            SegmentKind::Transmitted => "transmitted",
            SegmentKind::Ricochet => "ricochet",
        }
    }
}

/// How a segment ends.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum SegmentEnd {
    /// It hit a plate and spawned children (possibly all pruned).
    Plate,
    /// It reached the rear wall and was scored.
    RearWall,
    /// It met a plate edge-on (along the plate), where the equations do not apply; it stops.
    EdgeOn,
    /// It left the structure.
    Escaped,
}

impl SegmentEnd {
    pub fn name(self) -> &'static str {
        match self {
            SegmentEnd::Plate => "plate",
            SegmentEnd::RearWall => "rear_wall",
            SegmentEnd::EdgeOn => "edge_on",
            SegmentEnd::Escaped => "escaped",
        }
    }
}

/// One straight piece of a debris ray (SI).
#[derive(Debug, Clone, PartialEq)]
pub struct Segment {
    pub id: u32,
    pub parent: Option<u32>,
    pub kind: SegmentKind,
    /// Generation: 0 for the incident ray.
    pub depth: u32,
    pub start: Vec3,
    pub end: Vec3,
    /// Unit direction of travel.
    pub direction: Vec3,
    /// The solid hit at `end`, if any.
    pub plate: Option<usize>,
    /// Impact angle at `end` from the plate normal (rad), if a plate was hit.
    pub impact_angle: Option<Real>,
    /// The regime at the hit, if a plate other than the rear wall was hit.
    pub regime: Option<Regime>,
    pub warnings: Warnings,
    /// Kinetic energy / the projectile's.
    pub energy: Real,
    /// Mass / the projectile's.
    pub mass: Real,
    /// Speed / the projectile's.
    pub speed: Real,
    pub end_kind: SegmentEnd,
}

/// Counts and energy of the rays that were not followed.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Pruned {
    pub below_energy: u32,
    pub below_energy_energy: Real,
    pub beyond_depth: u32,
    pub beyond_depth_energy: Real,
    pub left_structure: u32,
    pub left_structure_energy: Real,
    /// Rays dropped because the trace reached its segment limit.
    pub segment_limit: u32,
    pub segment_limit_energy: Real,
}

/// Where the projectile's kinetic energy went (fractions; they sum to 1 up to round-off).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct EnergyBudget {
    /// Lost in impacts (penetration and the split).
    pub dissipated: Real,
    /// Stopped edge-on against a plate.
    pub edge_on: Real,
    /// Arrived at the rear wall (all of it, not only the normal part).
    pub rear_wall: Real,
    /// Left the structure or pruned (see [`Pruned`]).
    pub not_followed: Real,
}

impl EnergyBudget {
    pub fn total(&self) -> Real {
        self.dissipated + self.edge_on + self.rear_wall + self.not_followed
    }
}

/// What reached the rear wall.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct RearWallScore {
    pub reached: bool,
    /// Sum over arriving rays of energy times cos^2 of the impact angle.
    pub normal_energy: Real,
    /// Rays that arrived.
    pub arrivals: u32,
}

/// The chain of transmitted segments from the incident ray.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct MainPath {
    /// Segment ids (empty when segments are not recorded).
    pub segments: Vec<u32>,
    /// Solids hit, the bumper first.
    pub plates: Vec<usize>,
    /// Impact angles there (rad).
    pub impact_angles: Vec<Real>,
    /// Direction of the last main-path segment.
    pub final_direction: Vec3,
    /// Angle between that direction and the incidence direction (rad).
    pub final_deflection: Real,
}

/// The result of one trace.
#[derive(Debug, Clone, PartialEq)]
pub struct Trace {
    /// Incidence angle from +z (rad), azimuth of the incidence plane about z (rad).
    pub incidence: Real,
    pub azimuth: Real,
    /// Impact point offset on the front face (x, y) (m).
    pub offset: (Real, Real),
    /// Empty unless [`TraceOptions::record_segments`].
    pub segments: Vec<Segment>,
    /// Number of segments traced (recorded or not).
    pub segment_count: u32,
    pub main_path: MainPath,
    pub rear_wall: RearWallScore,
    pub pruned: Pruned,
    pub budget: EnergyBudget,
    /// Every warning of the trajectory equations at any impact of the tree, and how many
    /// impacts raised one (recorded or not), so commands report them as `angles` does.
    pub warnings: Warnings,
    pub warned_impacts: u32,
}

/// Which speed the trajectory equations see at each impact.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum EquationSpeed {
    /// The projectile's impact speed at every plate, as the paper does.
    Projectile,
    /// The ray's own (slowed) speed.
    Local,
}

/// The physics and pruning choices of a trace.
#[derive(Clone, Copy)]
pub struct TraceOptions<'a> {
    /// Projectile impact speed (m/s), diameter (m) and density (kg/m3).
    pub velocity: Real,
    pub diameter: Real,
    pub projectile_density: Real,
    pub coefficients: &'a CoefficientSet,
    pub model: &'a dyn DebrisModel,
    pub equation_speed: EquationSpeed,
    /// Rays below this kinetic-energy fraction are not followed.
    pub min_energy: Real,
    /// Rays of a higher generation than this are not followed.
    pub max_depth: u32,
    /// Hard bound on segments per trace.
    pub max_segments: u32,
    pub record_segments: bool,
}

impl<'a> TraceOptions<'a> {
    /// Defaults: energy threshold 1e-4, depth 16, 20 000 segments, paper speed convention.
    pub fn new(
        velocity: Real,
        diameter: Real,
        projectile_density: Real,
        coefficients: &'a CoefficientSet,
        model: &'a dyn DebrisModel,
    ) -> Self {
        Self {
            velocity,
            diameter,
            projectile_density,
            coefficients,
            model,
            equation_speed: EquationSpeed::Projectile,
            min_energy: 1e-4,
            max_depth: 16,
            max_segments: 20_000,
            record_segments: true,
        }
    }

    pub(crate) fn validate(&self) -> Result<(), RaytraceError> {
        let pos = |field: &'static str, v: Real, allowed: &'static str| {
            if v.is_finite() && v > 0.0 {
                Ok(())
            } else {
                Err(crate::invalid(field, v, allowed))
            }
        };
        pos("velocity_km_s", self.velocity / 1e3, "(0, inf) km/s")?;
        pos("diameter_mm", self.diameter * 1e3, "(0, inf) mm")?;
        pos(
            "projectile_density_g_cm3",
            self.projectile_density / 1e3,
            "(0, inf) g/cm3",
        )?;
        if !(self.min_energy.is_finite() && (0.0..1.0).contains(&self.min_energy)) {
            return Err(crate::invalid("min_energy", self.min_energy, "[0, 1)"));
        }
        if self.max_depth > 1000 {
            return Err(crate::invalid("max_depth", self.max_depth, "[0, 1000]"));
        }
        if self.max_segments == 0 {
            return Err(crate::invalid("max_segments", 0, "[1, 2^32)"));
        }
        Ok(())
    }
}

/// A ray waiting to be traced.
#[derive(Clone, Copy)]
struct Pending {
    parent: Option<u32>,
    kind: SegmentKind,
    depth: u32,
    origin: Vec3,
    dir: Vec3,
    mass: Real,
    speed: Real,
    leaving: [u32; 4],
    leaving_count: usize,
    main: bool,
    /// The cloud's diameter at the origin (m) and the tangent of its spread half-angle.
    diameter: Real,
    spread: Real,
}

impl Pending {
    fn energy(&self) -> Real {
        self.mass * self.speed * self.speed
    }
}

/// The incidence direction: `incidence` from +z, in the plane at `azimuth` about z from x-z.
pub fn incidence_direction(incidence: Real, azimuth: Real) -> Vec3 {
    let (s, c) = incidence.sin_cos();
    Vec3::new(s * azimuth.cos(), s * azimuth.sin(), c)
}

/// Traces the debris tree of one impact; `offset` is the impact point (x, y) on the front face.
pub fn trace(
    scene: &Scene,
    opts: &TraceOptions<'_>,
    incidence: Real,
    azimuth: Real,
    offset: (Real, Real),
) -> Result<Trace, RaytraceError> {
    let mut buf = CastBuffer::default();
    trace_with(scene, opts, incidence, azimuth, offset, &mut buf)
}

/// [`trace`] with a caller-owned cast buffer (sweeps reuse one per thread).
pub fn trace_with(
    scene: &Scene,
    opts: &TraceOptions<'_>,
    incidence: Real,
    azimuth: Real,
    offset: (Real, Real),
    buf: &mut CastBuffer,
) -> Result<Trace, RaytraceError> {
    opts.validate()?;
    if !(incidence.is_finite() && incidence.abs() < 89.0_f64.to_radians()) {
        return Err(crate::invalid(
            "incidence_deg",
            incidence.to_degrees(),
            "(-89, 89) deg",
        ));
    }
    if !azimuth.is_finite() {
        return Err(crate::invalid("azimuth_deg", azimuth, "a finite angle"));
    }
    let ((x0, x1), (y0, y1)) = scene.panel.extent;
    let (ox, oy) = offset;
    // The edge itself is on the face: a nanometre of slack absorbs the mm -> m round trip.
    const EDGE: Real = 1e-9;
    // Bounds printed in mm without the conversion's float noise (113.25, not 113.24999999999999).
    let mm = |v: Real| ricochet_units::tidy(v * 1e3);
    if !(ox.is_finite() && ox >= x0 - EDGE && ox <= x1 + EDGE) {
        return Err(crate::invalid(
            "offset_mm",
            mm(ox),
            &format!("[{}, {}] mm (the panel's front face)", mm(x0), mm(x1)),
        ));
    }
    if !(oy.is_finite() && oy >= y0 - EDGE && oy <= y1 + EDGE) {
        return Err(crate::invalid(
            "offset_y_mm",
            mm(oy),
            &format!("[{}, {}] mm (the panel's front face)", mm(y0), mm(y1)),
        ));
    }
    let (ox, oy) = (ox.clamp(x0, x1), oy.clamp(y0, y1));
    let d0 = incidence_direction(incidence, azimuth);
    let depth = scene.panel.back_z - scene.panel.front_z;
    let standoff = 0.25 * depth;
    let impact = Vec3::new(ox, oy, scene.panel.front_z);
    // A box around the panel: rays leaving it have left the structure.
    let lo = Vec3::new(x0, y0, scene.panel.front_z - standoff) - Vec3::repeat(1e-9);
    let hi = Vec3::new(x1, y1, scene.panel.back_z) + Vec3::repeat(1e-9);
    let max_t = 2.0 * (hi - lo).norm();

    let mut out = Trace {
        incidence,
        azimuth,
        offset,
        segments: Vec::new(),
        segment_count: 0,
        main_path: MainPath::default(),
        rear_wall: RearWallScore::default(),
        pruned: Pruned::default(),
        budget: EnergyBudget::default(),
        warnings: Warnings::default(),
        warned_impacts: 0,
    };
    let mut stack = vec![Pending {
        parent: None,
        kind: SegmentKind::Incident,
        depth: 0,
        origin: impact - d0 * standoff,
        dir: d0,
        mass: 1.0,
        speed: 1.0,
        leaving: [0; 4],
        leaving_count: 0,
        main: true,
        diameter: opts.diameter,
        spread: 0.0,
    }];
    let mut last_main_dir = d0;
    while let Some(ray) = stack.pop() {
        let energy = ray.energy();
        if out.segment_count >= opts.max_segments {
            out.pruned.segment_limit += 1;
            out.pruned.segment_limit_energy += energy;
            out.budget.not_followed += energy;
            continue;
        }
        let id = out.segment_count;
        out.segment_count += 1;
        if ray.main && opts.record_segments {
            out.main_path.segments.push(id);
        }
        let hit = scene.first_crossing(
            ray.origin,
            ray.dir,
            max_t,
            &ray.leaving[..ray.leaving_count],
            buf,
        );
        let mut seg = Segment {
            id,
            parent: ray.parent,
            kind: ray.kind,
            depth: ray.depth,
            start: ray.origin,
            end: ray.origin,
            direction: ray.dir,
            plate: None,
            impact_angle: None,
            regime: None,
            warnings: Warnings::default(),
            energy,
            mass: ray.mass,
            speed: ray.speed,
            end_kind: SegmentEnd::Escaped,
        };
        let Some(hit) = hit else {
            if ray.kind == SegmentKind::Incident {
                return Err(crate::invalid(
                    "offset_mm",
                    format!("({}, {})", ox * 1e3, oy * 1e3),
                    "a point on a bumper; the incident ray meets no plate",
                ));
            }
            seg.end = ray.origin + ray.dir * exit_distance(ray.origin, ray.dir, lo, hi);
            out.pruned.left_structure += 1;
            out.pruned.left_structure_energy += energy;
            out.budget.not_followed += energy;
            if opts.record_segments {
                out.segments.push(seg);
            }
            continue;
        };
        if ray.kind == SegmentKind::Incident && scene.role(hit.solid) != Role::Bumper {
            return Err(crate::invalid(
                "offset_mm",
                format!("({}, {})", ox * 1e3, oy * 1e3),
                &format!(
                    "a point on a bumper; the incident ray meets `{}` first",
                    scene.solid(hit.solid).name
                ),
            ));
        }
        let p_in = ray.origin + ray.dir * hit.t_in;
        let p_out = ray.origin + ray.dir * hit.t_out;
        seg.end = p_in;
        seg.plate = Some(hit.solid);
        let solid = scene.solid(hit.solid);
        let mut n = solid.shape.normal_at(p_in);
        let mut cos_t = ray.dir.dot(&n);
        if cos_t < 0.0 {
            n = -n;
            cos_t = -cos_t;
        }
        let cos_t = cos_t.min(1.0);
        let theta = snap_to_regime_boundary(cos_t.acos());
        seg.impact_angle = Some(theta);
        if ray.main {
            out.main_path.plates.push(hit.solid);
            out.main_path.impact_angles.push(theta);
        }
        if solid.role == Role::RearWall {
            seg.end_kind = SegmentEnd::RearWall;
            out.rear_wall.reached = true;
            out.rear_wall.arrivals += 1;
            out.rear_wall.normal_energy += energy * cos_t * cos_t;
            out.budget.rear_wall += energy;
            if opts.record_segments {
                out.segments.push(seg);
            }
            continue;
        }
        // Edge-on (within 1e-9 rad of grazing): the equations need theta < 90 deg.
        if cos_t < 1e-9 {
            seg.end_kind = SegmentEnd::EdgeOn;
            out.budget.edge_on += energy;
            if opts.record_segments {
                out.segments.push(seg);
            }
            continue;
        }
        seg.end_kind = SegmentEnd::Plate;
        let props = scene.props[hit.solid];
        let v_eq = match opts.equation_speed {
            EquationSpeed::Projectile => opts.velocity,
            EquationSpeed::Local => opts.velocity * ray.speed,
        };
        let imp = Impact::new(
            theta,
            v_eq,
            props.sound_speed,
            solid.thickness,
            opts.diameter,
        )
        .map_err(|source| RaytraceError::Trajectory {
            plate: solid.name.clone(),
            segment: id,
            source,
        })?;
        let angles = trajectory_angles(&imp, opts.coefficients);
        seg.regime = Some(angles.regime);
        seg.warnings = angles.warnings;
        out.warnings = out.warnings.union(angles.warnings);
        out.warned_impacts += !angles.warnings.is_empty() as u32;
        // The cloud has spread on its way from its origin to the plate.
        let cloud_diameter = ray.diameter + 2.0 * hit.t_in * ray.spread;
        let outcome = opts.model.outcome(&ImpactContext {
            incidence: theta,
            regime: angles.regime,
            speed: opts.velocity * ray.speed,
            plate_density: props.density,
            plate_thickness: solid.thickness,
            crossed_thickness: (hit.t_out - hit.t_in) * cos_t,
            projectile_density: opts.projectile_density,
            projectile_diameter: opts.diameter,
            ray_mass: ray.mass,
            cloud_diameter,
        });
        let tang = ray.dir - n * cos_t;
        let tn = tang.norm();
        let t_hat = if tn > 1e-12 {
            tang / tn
        } else {
            any_perpendicular(n)
        };
        let mut children_energy = 0.0;
        // Ricochet first on the stack so the transmitted (main) branch is traced first.
        if let Some(c) = outcome.ricochet {
            let a = angles.ricochet;
            // The ricochet leaves the entry face; a ray that entered through an edge (along the
            // plate, or at a joint) starts it from the entry face next to where it came in.
            let s_n = solid.shape.mid_offset(p_in) * n.dot(&solid.shape.normal_at(p_in)).signum();
            let origin = p_in - n * (solid.thickness / 2.0 + s_n).max(0.0);
            let child = Pending {
                parent: Some(id),
                kind: SegmentKind::Ricochet,
                depth: ray.depth + 1,
                origin,
                dir: (t_hat * a.cos() - n * a.sin()).normalize(),
                mass: ray.mass * c.mass_ratio,
                speed: ray.speed * c.speed_ratio,
                leaving: [hit.solid as u32, 0, 0, 0],
                leaving_count: 1,
                main: false,
                diameter: cloud_diameter,
                spread: c.spread,
            };
            children_energy += child.energy();
            push_child(child, opts, &mut stack, &mut out, id, solid.name.as_str())?;
        }
        if let Some(c) = outcome.transmitted {
            let g = angles.transmitted;
            let child = Pending {
                parent: Some(id),
                kind: SegmentKind::Transmitted,
                depth: ray.depth + 1,
                origin: p_out,
                dir: (n * g.cos() + t_hat * g.sin()).normalize(),
                mass: ray.mass * c.mass_ratio,
                speed: ray.speed * c.speed_ratio,
                leaving: hit.group,
                leaving_count: hit.count,
                main: ray.main,
                diameter: cloud_diameter,
                spread: c.spread,
            };
            if ray.main {
                last_main_dir = child.dir;
            }
            children_energy += child.energy();
            push_child(child, opts, &mut stack, &mut out, id, solid.name.as_str())?;
        }
        out.budget.dissipated += energy - children_energy;
        if opts.record_segments {
            out.segments.push(seg);
        }
    }
    out.main_path.final_direction = last_main_dir;
    out.main_path.final_deflection = last_main_dir.dot(&d0).clamp(-1.0, 1.0).acos();
    if opts.record_segments {
        out.segments.sort_unstable_by_key(|s| s.id);
    }
    Ok(out)
}

/// Checks a child for NaN/inf, then queues it or counts it as pruned.
fn push_child(
    child: Pending,
    opts: &TraceOptions<'_>,
    stack: &mut Vec<Pending>,
    out: &mut Trace,
    parent: u32,
    plate: &str,
) -> Result<(), RaytraceError> {
    let e = child.energy();
    let finite = child.dir.iter().all(|c| c.is_finite()) && e.is_finite() && child.mass.is_finite();
    if !finite {
        return Err(RaytraceError::NonFinite {
            segment: parent,
            plate: plate.to_string(),
            quantity: if e.is_finite() { "direction" } else { "energy" },
        });
    }
    if e < opts.min_energy {
        out.pruned.below_energy += 1;
        out.pruned.below_energy_energy += e;
        out.budget.not_followed += e;
    } else if child.depth > opts.max_depth {
        out.pruned.beyond_depth += 1;
        out.pruned.beyond_depth_energy += e;
        out.budget.not_followed += e;
    } else {
        stack.push(child);
    }
    Ok(())
}

/// Angles within 1e-9 rad of the 45 and 75 deg regime boundaries are put on them: a plate
/// drawn at exactly 45 deg ricochets whatever the last bit of its coordinates.
fn snap_to_regime_boundary(theta: Real) -> Real {
    for b in [RICOCHET_ONSET_DEG, TRANSMISSION_CUTOFF_DEG] {
        let b = b.to_radians();
        if (theta - b).abs() < 1e-9 {
            return b;
        }
    }
    theta
}

fn any_perpendicular(n: Vec3) -> Vec3 {
    let a = if n.x.abs() < 0.9 {
        Vec3::x()
    } else {
        Vec3::y()
    };
    (a - n * a.dot(&n)).normalize()
}

/// Distance along the ray from `o` (inside the box) to the box boundary.
fn exit_distance(o: Vec3, d: Vec3, lo: Vec3, hi: Vec3) -> Real {
    let mut t = Real::INFINITY;
    for k in 0..3 {
        if d[k] > 1e-15 {
            t = t.min((hi[k] - o[k]) / d[k]);
        } else if d[k] < -1e-15 {
            t = t.min((lo[k] - o[k]) / d[k]);
        }
    }
    if t.is_finite() {
        t.max(0.0)
    } else {
        0.0
    }
}
