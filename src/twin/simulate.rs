//! CPU twin of the guide dynamics (shaders/simulate.wgsl, render/passes/simulate.rs): the guides' state (positions and
//! previous positions), their styled rest pose in the head's frame, the head's rigid transform at the frame's start
//! and end, the scalp's signed distance field and the dynamics settings in; the state one frame (`substeps` fixed
//! steps of 1 / (fps x substeps)) later out.
//!
//! One sub-step, per guide, root to tip (the WGSL does exactly this, one invocation per guide):
//! 1. the root is pinned to the moving scalp (the head's transform interpolated across the frame: translation lerp,
//!    rotation nlerp);
//! 2. Verlet integration: velocity (position - previous) damped by `damping x dt` and dragged toward the wind's
//!    velocity by `drag x dt` (both clamped to 1, so neither can add energy), plus gravity and the balancing force;
//! 3. global shape: every vertex pulled toward its styled position carried by the head, by `global_stiffness`;
//! 4. local shape: every segment pulled toward its styled direction relative to its parent segment (the rotation that
//!    carries the parent's styled direction onto its current one), by `local_stiffness`; both stiffnesses are per step
//!    of 1/192 s ([`REFERENCE_STEP_S`], the defaults' step) and converted to the actual step, so sub-steps and the frame
//!    rate do not change how stiff the hair is;
//! 5. collision: a vertex closer to the scalp than `collision_margin` (the SDF, in the head's frame; or than its own rest
//!    distance, where the styled pose is nearer) is pushed out along the field's gradient; its velocity loses its inward normal part and `friction` of its tangential part;
//! 6. follow the leader: every segment set back to its rest length, so guides are inextensible.
//!
//! Gravity and the styled pose: the bake styled every guide in equilibrium under `gravity` (the elastica), so the rest
//! pose is pre-compensated: a balancing force, fixed in the head's frame, cancels the gravity the head felt at bake
//! (`-R(t) g`). At rest it cancels gravity exactly (no sag, nothing moves); a head that tips over lets the hair fall by
//! the difference, and head motion, wind and drag act in full.

use glam::{Quat, Vec3};

/// The head's rigid transform: `p_world = rotation * p_head + translation`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Rigid {
    /// Rotation.
    pub rotation: Quat,
    /// Translation.
    pub translation: Vec3,
}

impl Default for Rigid {
    fn default() -> Self {
        Rigid::IDENTITY
    }
}

impl Rigid {
    /// No motion.
    pub const IDENTITY: Rigid = Rigid {
        rotation: Quat::IDENTITY,
        translation: Vec3::ZERO,
    };

    /// From `scalp.translate` and `scalp.rotate` (degrees, Euler X, then Y, then Z: R = Rz Ry Rx).
    pub fn from_euler_deg(translate: [f32; 3], rotate_deg: [f32; 3]) -> Rigid {
        let [x, y, z] = rotate_deg.map(|d| d.to_radians());
        Rigid {
            rotation: (Quat::from_rotation_z(z) * Quat::from_rotation_y(y) * Quat::from_rotation_x(x)).normalize(),
            translation: Vec3::from(translate),
        }
    }

    /// A point from the head's frame to the world.
    pub fn point(&self, p: Vec3) -> Vec3 {
        self.rotation * p + self.translation
    }

    /// A world point into the head's frame.
    pub fn inverse_point(&self, p: Vec3) -> Vec3 {
        self.rotation.conjugate() * (p - self.translation)
    }

    /// Between `a` (t = 0) and `b` (t = 1): translation lerp, rotation nlerp along the shorter arc.
    pub fn lerp(a: &Rigid, b: &Rigid, t: f32) -> Rigid {
        let qb = if a.rotation.dot(b.rotation) < 0.0 {
            -b.rotation
        } else {
            b.rotation
        };
        let q = a.rotation * (1.0 - t) + qb * t;
        Rigid {
            rotation: if q.length_squared() > 0.0 {
                q.normalize()
            } else {
                a.rotation
            },
            translation: a.translation.lerp(b.translation, t),
        }
    }

    /// True when it moves nothing.
    pub fn is_identity(&self) -> bool {
        self.translation == Vec3::ZERO && (self.rotation == Quat::IDENTITY || self.rotation == -Quat::IDENTITY)
    }
}

/// A signed distance field on a voxel grid, in the head's frame (negative inside the mesh).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Sdf {
    /// The first voxel's centre.
    pub origin: Vec3,
    /// Edge of one voxel.
    pub voxel: f32,
    /// Voxels per axis.
    pub dims: [u32; 3],
    /// `dims[0] x dims[1] x dims[2]` distances, x fastest.
    pub distances: Vec<f32>,
}

impl Sdf {
    /// True when it holds a field (an empty one collides with nothing).
    pub fn is_empty(&self) -> bool {
        self.distances.is_empty() || self.dims.contains(&0)
    }

    fn at(&self, x: i32, y: i32, z: i32) -> f32 {
        let [nx, ny, nz] = self.dims.map(|d| d as i32);
        let (x, y, z) = (x.clamp(0, nx - 1), y.clamp(0, ny - 1), z.clamp(0, nz - 1));
        self.distances[(x + nx * (y + ny * z)) as usize]
    }

    /// Trilinear distance at `p` (head frame); outside the grid, the nearest cell's value plus the distance to the grid.
    pub fn distance(&self, p: Vec3) -> f32 {
        if self.is_empty() {
            return f32::MAX;
        }
        let hi = Vec3::new(
            self.dims[0] as f32 - 1.0,
            self.dims[1] as f32 - 1.0,
            self.dims[2] as f32 - 1.0,
        );
        let g = (p - self.origin) / self.voxel;
        let c = g.clamp(Vec3::ZERO, hi);
        let outside = (g - c).length() * self.voxel;
        let f = c.floor();
        let t = c - f;
        let (x, y, z) = (f.x as i32, f.y as i32, f.z as i32);
        let lerp = |a: f32, b: f32, t: f32| a + (b - a) * t;
        let c00 = lerp(self.at(x, y, z), self.at(x + 1, y, z), t.x);
        let c10 = lerp(self.at(x, y + 1, z), self.at(x + 1, y + 1, z), t.x);
        let c01 = lerp(self.at(x, y, z + 1), self.at(x + 1, y, z + 1), t.x);
        let c11 = lerp(self.at(x, y + 1, z + 1), self.at(x + 1, y + 1, z + 1), t.x);
        lerp(lerp(c00, c10, t.y), lerp(c01, c11, t.y), t.z) + outside
    }

    /// The field's unit gradient at `p` (central differences of half a voxel); zero where it is flat.
    pub fn gradient(&self, p: Vec3) -> Vec3 {
        let h = self.voxel * 0.5;
        let d = |o: Vec3| self.distance(p + o) - self.distance(p - o);
        Vec3::new(d(Vec3::X * h), d(Vec3::Y * h), d(Vec3::Z * h)).normalize_or_zero()
    }
}

/// The dynamics settings of one step (from the groom's `dynamics` section).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SimParams {
    /// Pull toward the styled position per sub-step, 0..=1.
    pub global_stiffness: f32,
    /// Pull toward the styled segment direction per sub-step, 0..=1.
    pub local_stiffness: f32,
    /// Velocity lost per second.
    pub damping: f32,
    /// Sub-steps per frame.
    pub substeps: u32,
    /// Frames per second.
    pub fps: f32,
    /// Gravity (scene units / s²).
    pub gravity: Vec3,
    /// Mean wind velocity.
    pub wind: Vec3,
    /// Gust amplitude, a fraction of the wind.
    pub gust_strength: f32,
    /// Gust frequency, Hz.
    pub gust_frequency: f32,
    /// Drag toward the wind per second.
    pub drag: f32,
    /// Distance kept from the scalp.
    pub collision_margin: f32,
    /// Tangential velocity lost on contact, 0..=1.
    pub friction: f32,
}

impl SimParams {
    /// From a groom's `dynamics` section.
    pub fn from_groom(g: &crate::groom::schema::Groom) -> SimParams {
        let d = &g.dynamics;
        SimParams {
            global_stiffness: d.global_stiffness.clamp(0.0, 1.0),
            local_stiffness: d.local_stiffness.clamp(0.0, 1.0),
            damping: d.damping.max(0.0),
            substeps: d.substeps.max(1),
            fps: d.fps.max(1e-3),
            gravity: Vec3::from(d.gravity),
            wind: Vec3::from(d.wind),
            gust_strength: d.gust_strength.max(0.0),
            gust_frequency: d.gust_frequency.max(0.0),
            drag: d.drag.max(0.0),
            collision_margin: d.collision_margin.max(0.0),
            friction: d.friction.clamp(0.0, 1.0),
        }
    }

    /// The fixed time step, seconds.
    pub fn dt(&self) -> f32 {
        1.0 / (self.fps * self.substeps as f32)
    }

    /// A per-step pull `k` (stated at [`REFERENCE_STEP_S`]) at this time step: `1 - (1 - k)^(dt / reference)`, so the
    /// hair is as stiff whatever the sub-steps and frame rate (one pull per step at 1,000 steps a second would
    /// otherwise be five times as stiff as at 192).
    pub fn per_step(&self, k: f32) -> f32 {
        if k >= 1.0 {
            return 1.0;
        }
        1.0 - (1.0 - k.clamp(0.0, 1.0)).powf(self.dt() / REFERENCE_STEP_S)
    }
}

/// The time step the stiffnesses are stated at: the defaults' 24 fps x 8 sub-steps.
pub const REFERENCE_STEP_S: f32 = 1.0 / 192.0;

impl SimParams {
    /// The wind's velocity at time `t` (seconds): the mean wind scaled by a smooth, deterministic gust.
    pub fn wind_at(&self, t: f32) -> Vec3 {
        self.wind * (1.0 + self.gust_strength * gust(t * self.gust_frequency))
    }
}

/// A smooth gust in -1..=1 at phase `x` (cycles): two incommensurate sines.
pub fn gust(x: f32) -> f32 {
    let tau = std::f32::consts::TAU;
    0.6 * (tau * x).sin() + 0.4 * (tau * 2.13 * x + 1.3).sin()
}

/// The styled guides in the head's frame: what the shape constraints pull toward.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Rest {
    /// Points per guide.
    pub points_per_guide: u32,
    /// `guides x points_per_guide` styled points, head frame, guide-major, root first.
    pub points: Vec<Vec3>,
    /// Each guide's root normal, head frame.
    pub normals: Vec<Vec3>,
    /// Per point: the distance collision keeps it from the scalp, `min(collision_margin, its rest distance)` (so the
    /// rest pose itself never collides: a styled vertex nearer than the margin is kept where it is, not pushed).
    pub clearance: Vec<f32>,
}

impl Rest {
    /// Number of guides.
    pub fn guides(&self) -> usize {
        self.normals.len()
    }

    /// Rest length of segment `i` (from point i - 1 to i) of guide `g`.
    pub fn segment_length(&self, g: usize, i: usize) -> f32 {
        let n = self.points_per_guide as usize;
        (self.points[g * n + i] - self.points[g * n + i - 1]).length()
    }
}

/// The simulated guides: positions and previous positions, world space, guide-major.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct State {
    /// Positions.
    pub positions: Vec<Vec3>,
    /// Positions one sub-step ago.
    pub previous: Vec<Vec3>,
    /// Sub-steps taken since the start (the clock of the wind).
    pub step: u32,
}

impl State {
    /// At rest in the styled pose carried by `head`.
    pub fn at_rest(rest: &Rest, head: &Rigid) -> State {
        let positions: Vec<Vec3> = rest.points.iter().map(|&p| head.point(p)).collect();
        State {
            previous: positions.clone(),
            positions,
            step: 0,
        }
    }

    /// Kinetic energy per unit mass of every vertex, 0.5 Σ v² with v = (position - previous) / dt.
    pub fn kinetic_energy(&self, dt: f32) -> f64 {
        self.positions
            .iter()
            .zip(&self.previous)
            .map(|(p, q)| ((*p - *q) / dt).length_squared() as f64 * 0.5)
            .sum()
    }
}

/// The shortest-arc rotation from unit `a` to unit `b` (identity when either is zero or they are opposite).
pub fn arc(a: Vec3, b: Vec3) -> Quat {
    let d = a.dot(b);
    if d < -0.999_999 || a == Vec3::ZERO || b == Vec3::ZERO {
        return Quat::IDENTITY;
    }
    let c = a.cross(b);
    Quat::from_xyzw(c.x, c.y, c.z, 1.0 + d).normalize()
}

/// One sub-step of every guide, `head` the transform at the sub-step's end.
pub fn substep(state: &mut State, rest: &Rest, head: &Rigid, sdf: &Sdf, p: &SimParams) {
    let dt = p.dt();
    let t = state.step as f32 * dt;
    let n = rest.points_per_guide as usize;
    let wind_step = p.wind_at(t) * dt;
    let keep = (1.0 - p.damping * dt).clamp(0.0, 1.0);
    let toward_wind = (p.drag * dt).clamp(0.0, 1.0);
    let accel = (p.gravity - head.rotation * p.gravity) * dt * dt;
    let (global, local) = (p.per_step(p.global_stiffness), p.per_step(p.local_stiffness));
    for g in 0..rest.guides() {
        let base = g * n;
        // 1. The root rides on the scalp.
        let root = head.point(rest.points[base]);
        state.previous[base] = root;
        state.positions[base] = root;
        // 2. Verlet.
        for i in 1..n {
            let (x, x_prev) = (state.positions[base + i], state.previous[base + i]);
            let v = (x - x_prev) * keep;
            let v = v + (wind_step - v) * toward_wind;
            state.previous[base + i] = x;
            state.positions[base + i] = x + v + accel;
        }
        // 3. Global shape.
        for i in 1..n {
            let target = head.point(rest.points[base + i]);
            let x = state.positions[base + i];
            state.positions[base + i] = x + (target - x) * global;
        }
        // 4. Local shape, root to tip: each segment toward its styled direction relative to its parent.
        let mut parent_now = head.rotation * rest.normals[g];
        let mut parent_rest = parent_now;
        for i in 1..n {
            let a = state.positions[base + i - 1];
            let seg_rest = head.rotation * (rest.points[base + i] - rest.points[base + i - 1]);
            let target = a + arc(parent_rest, parent_now) * seg_rest;
            let x = state.positions[base + i];
            let x = x + (target - x) * local;
            state.positions[base + i] = x;
            parent_rest = seg_rest.normalize_or_zero();
            parent_now = (x - a).normalize_or_zero();
        }
        // 5. Collision with the scalp, 6. follow the leader.
        for i in 1..n {
            let mut x = state.positions[base + i];
            if !sdf.is_empty() {
                let local = head.inverse_point(x);
                let keep_off = rest.clearance.get(base + i).copied().unwrap_or(p.collision_margin);
                let depth = keep_off.min(p.collision_margin) - sdf.distance(local);
                if depth > 0.0 {
                    let normal = head.rotation * sdf.gradient(local);
                    x += normal * depth;
                    let v = x - state.previous[base + i];
                    let vn = v.dot(normal);
                    let tangential = v - normal * vn;
                    let v = tangential * (1.0 - p.friction) + normal * vn.max(0.0);
                    state.previous[base + i] = x - v;
                }
            }
            let a = state.positions[base + i - 1];
            let length = rest.segment_length(g, i);
            let dir = (x - a).normalize_or_zero();
            let dir = if dir == Vec3::ZERO {
                (head.rotation * (rest.points[base + i] - rest.points[base + i - 1])).normalize_or_zero()
            } else {
                dir
            };
            state.positions[base + i] = a + dir * length;
        }
    }
    state.step = state.step.wrapping_add(1);
}

/// One frame: `substeps` sub-steps, the head moving from `from` to `to` across it.
pub fn frame(state: &mut State, rest: &Rest, from: &Rigid, to: &Rigid, sdf: &Sdf, p: &SimParams) {
    let s = p.substeps.max(1);
    for k in 1..=s {
        let head = Rigid::lerp(from, to, k as f32 / s as f32);
        substep(state, rest, &head, sdf, p);
    }
}
