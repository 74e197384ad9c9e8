//! Styling at bake: guides, the scalp mesh and the groom's `length`, `comb`, `gravity` and `collision` sections in; the guides shaped in that order, and a report of how the hair sits on the scalp, out.
//!
//! Every stage is skipped entirely when it is off (its strength 0, collision disabled), so
//! a groom that styles nothing bakes byte for byte as before. All stages are deterministic:
//! the only randomness is the per-guide length variation, hashed from (seed, guide).
//!
//! 1. **length**: each guide keeps `keep x (1 - variation x u)` of its arc length, its
//!    control points re-spaced evenly along what is kept.
//! 2. **comb**: each segment's direction is turned by the rotation that takes the root
//!    normal toward the combed direction (projected onto the scalp's tangent plane at the
//!    root), by `strength x smoothstep(0, root_blend, s / L)` of the way; lengths are kept.
//!    With `parting`, guides behind the plane through `part_origin` normal to the direction
//!    are combed the other way and put in group 1 (the others in group 0).
//! 3. **gravity**: a static equilibrium of the guide as an inextensible elastica under its
//!    own weight. Every segment is a rigid link; at the joint at arc length `s` the bending
//!    moment is that of the weight beyond it, `M(s) = rho g sum_k m_k (c_k - p(s)) x g`,
//!    the curvature `M / EI(s)` with `EI(s) = EI_tip (1 + (ratio - 1)(1 - s/L)^2)`, and the
//!    shape is the rest shape bent by the integrated curvature. The moments depend on the
//!    shape, so it is solved by damped fixed-point iteration ([`GRAVITY_ITERATIONS`]) on a
//!    chain of [`GRAVITY_LINKS`] equal links laid along the guide, whose rotations then
//!    turn the guide's own segments.
//!    `strength = rho g L^3 / EI_root` is dimensionless: the same groom droops alike at any
//!    scale and (up to the discretisation of the links) any number of control points.
//! 4. **collision**: vertices inside the scalp, or nearer than `margin`, are moved to the
//!    closest point on the mesh plus `margin` along its normal; then the segment lengths are
//!    restored root to tip (follow the leader), until nothing moves or [`COLLISION_ROUNDS`]; what is still inside is
//!    reported.

use super::bind::Bvh;
use super::guides::GuideSet;
use super::mesh::Mesh;
use super::rng::{strand_hash, unit_f32};
use super::schema::{CombToward, Groom};
use glam::{Quat, Vec3};

/// Fixed-point iterations of the gravity solve.
pub const GRAVITY_ITERATIONS: usize = 64;
/// Rounds of collision projection and length restoration.
pub const COLLISION_ROUNDS: usize = 12;
/// Hash salt of the per-guide length variation.
const SALT_LENGTH: u32 = 0x4c45_4e47; // "LENG"

/// How the styled hair sits on the scalp (collision stage), for the user.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Report {
    /// Stages that ran, in order.
    pub stages: Vec<&'static str>,
    /// Guide vertices (roots excluded) checked against the scalp.
    pub checked: usize,
    /// Vertices still inside the scalp after collision.
    pub inside: usize,
    /// The deepest of them (0 when none).
    pub worst_depth: f32,
}

/// True when any bake-time styling stage is on.
pub fn any(groom: &Groom) -> bool {
    groom.length.keep < 1.0
        || groom.length.variation > 0.0
        || groom.comb.strength > 0.0
        || groom.gravity.strength > 0.0
        || groom.collision.enabled
}

/// Style `set` in place (length, comb, gravity, collision), each stage only when it is on.
pub fn style(groom: &Groom, set: &mut GuideSet, mesh: &Mesh) -> Report {
    let mut report = Report::default();
    let c = set.control_points as usize;
    if set.count() == 0 || c < 2 {
        return report;
    }
    let l = &groom.length;
    if l.keep < 1.0 || l.variation > 0.0 {
        report.stages.push("length");
        for i in 0..set.count() {
            let u = unit_f32(strand_hash(groom.guides.seed, i as u32, 0, SALT_LENGTH));
            let keep = l.keep * (1.0 - l.variation * u);
            cut(&mut set.points[i * c..(i + 1) * c], keep);
            set.lengths[i] = polyline_length(set.guide(i));
        }
    }
    if groom.comb.strength > 0.0 {
        report.stages.push("comb");
        let parting = groom.comb.parting && groom.comb.toward == CombToward::Direction;
        if parting {
            set.group = vec![0; set.count()];
        }
        for i in 0..set.count() {
            let (root, n) = (set.roots[i], set.normals[i]);
            let mut wanted = match groom.comb.toward {
                CombToward::Direction => Vec3::from(groom.comb.vector),
                CombToward::Point => Vec3::from(groom.comb.vector) - root,
            };
            if parting && (root - Vec3::from(groom.comb.part_origin)).dot(wanted) < 0.0 {
                wanted = -wanted;
                set.group[i] = 1;
            }
            comb(
                &mut set.points[i * c..(i + 1) * c],
                n,
                wanted,
                groom.comb.strength,
                groom.comb.root_blend,
            );
        }
    }
    if groom.gravity.strength > 0.0 {
        report.stages.push("gravity");
        let g = Vec3::from(groom.gravity.direction).normalize_or_zero();
        if g != Vec3::ZERO {
            let (strength, ratio) = (groom.gravity.strength, groom.gravity.stiffness_ratio);
            for_each_guide(&mut set.points, c, |p| droop(p, g, strength, ratio));
        }
    }
    if groom.collision.enabled {
        report.stages.push("collision");
        let bvh = Bvh::new(mesh);
        let margin = groom.collision.margin;
        let left = std::sync::Mutex::new((0usize, 0.0f32));
        for_each_guide(&mut set.points, c, |p| {
            let (inside, worst) = collide(p, &bvh, margin);
            if inside > 0 {
                let mut l = left.lock().unwrap_or_else(|e| e.into_inner());
                l.0 += inside;
                l.1 = l.1.max(worst);
            }
        });
        let (inside, worst) = left.into_inner().unwrap_or_else(|e| e.into_inner());
        report.checked = set.count() * (c - 1);
        report.inside = inside;
        report.worst_depth = worst;
    }
    report
}

/// Run `f` on every guide's control points, on as many threads as the machine has.
fn for_each_guide(points: &mut [Vec3], c: usize, f: impl Fn(&mut [Vec3]) + Sync) {
    let threads = std::thread::available_parallelism().map_or(1, |n| n.get()).min(8);
    let guides = points.len() / c;
    let per = guides.div_ceil(threads).max(1) * c;
    std::thread::scope(|scope| {
        for chunk in points.chunks_mut(per) {
            let f = &f;
            scope.spawn(move || chunk.chunks_exact_mut(c).for_each(f));
        }
    });
}

/// Length of a polyline.
pub fn polyline_length(p: &[Vec3]) -> f32 {
    p.windows(2).map(|w| w[0].distance(w[1])).sum()
}

/// Keep `keep` of the polyline's arc length, re-spacing its points evenly along it.
fn cut(p: &mut [Vec3], keep: f32) {
    let total = polyline_length(p);
    if total.is_nan() || total <= 0.0 {
        return;
    }
    let src: Vec<Vec3> = p.to_vec();
    let n = p.len();
    let mut seg = 0usize;
    let mut walked = 0.0f32;
    for (k, out) in p.iter_mut().enumerate() {
        let s = total * keep * k as f32 / (n - 1) as f32;
        while seg + 2 < n && walked + src[seg].distance(src[seg + 1]) < s {
            walked += src[seg].distance(src[seg + 1]);
            seg += 1;
        }
        let len = src[seg].distance(src[seg + 1]);
        let t = if len > 0.0 {
            ((s - walked) / len).clamp(0.0, 1.0)
        } else {
            0.0
        };
        *out = src[seg].lerp(src[seg + 1], t);
    }
}

/// Turn each segment from the root normal toward `wanted` (projected onto the tangent plane), by `strength x
/// smoothstep(0, blend, s / L)` of the way. Segment lengths are kept.
fn comb(p: &mut [Vec3], n: Vec3, wanted: Vec3, strength: f32, blend: f32) {
    let tangent = wanted - n * wanted.dot(n);
    if tangent.length_squared() < 1e-12 || n.length_squared() < 0.5 {
        return;
    }
    let full = Quat::from_rotation_arc(n, tangent.normalize());
    let total = polyline_length(p);
    if total.is_nan() || total <= 0.0 {
        return;
    }
    let mut s = 0.0f32;
    let mut at = p[0];
    for k in 0..p.len() - 1 {
        let d = p[k + 1] - p[k];
        let len = d.length();
        let x = ((s + 0.5 * len) / total / blend).clamp(0.0, 1.0);
        let w = strength * x * x * (3.0 - 2.0 * x);
        s += len;
        let next = at + Quat::IDENTITY.slerp(full, w) * d;
        p[k] = at;
        at = next;
    }
    let last = p.len() - 1;
    p[last] = at;
}

/// Links of the chain the gravity equilibrium is solved on, whatever a guide's control point count.
pub const GRAVITY_LINKS: usize = 16;

/// The gravity equilibrium of one guide (see the module docs). `g` is unit.
///
/// The equilibrium is solved on a chain of [`GRAVITY_LINKS`] equal links laid along the guide's rest shape
/// ([`solve_chain`]); the rotation it finds at each arc length (interpolated between link midpoints) then turns the
/// guide's own segments, so their lengths are kept exactly and the shape does not depend on the control point count
/// beyond how finely the rest shape is sampled.
fn droop(p: &mut [Vec3], g: Vec3, strength: f32, ratio: f32) {
    droop_n(p, g, strength, ratio, GRAVITY_ITERATIONS)
}

fn droop_n(p: &mut [Vec3], g: Vec3, strength: f32, ratio: f32, iterations: usize) {
    let lens: Vec<f32> = p.windows(2).map(|w| w[0].distance(w[1])).collect();
    let total: f32 = lens.iter().sum();
    if total.is_nan() || total <= 0.0 {
        return;
    }
    let dirs: Vec<Vec3> = p
        .windows(2)
        .zip(&lens)
        .map(|(w, l)| if *l > 0.0 { (w[1] - w[0]) / *l } else { Vec3::ZERO })
        .collect();
    // Arc length at each segment's midpoint.
    let mids: Vec<f32> = lens
        .iter()
        .scan(0.0f32, |s, l| {
            let m = *s + 0.5 * l;
            *s += l;
            Some(m)
        })
        .collect();
    let h = total / GRAVITY_LINKS as f32;
    let rest: Vec<Vec3> = (0..GRAVITY_LINKS)
        .map(|j| segment_direction(&dirs, &lens, (j as f32 + 0.5) * h))
        .collect();
    let turns = solve_chain(&rest, h, g, strength, ratio, iterations);
    let mut at_pos = p[0];
    for k in 0..lens.len() {
        // The chain's rotation at this segment's midpoint, between the two nearest link midpoints.
        let x = (mids[k] / h - 0.5).clamp(0.0, (GRAVITY_LINKS - 1) as f32);
        let j = (x.floor() as usize).min(GRAVITY_LINKS - 2);
        let q = turns[j].slerp(turns[j + 1], x - j as f32);
        p[k] = at_pos;
        at_pos += q * dirs[k] * lens[k];
    }
    let last = p.len() - 1;
    p[last] = at_pos;
}

/// The direction of the polyline segment holding arc length `s`.
fn segment_direction(dirs: &[Vec3], lens: &[f32], s: f32) -> Vec3 {
    let mut walked = 0.0f32;
    for (d, l) in dirs.iter().zip(lens) {
        walked += l;
        if walked >= s {
            return *d;
        }
    }
    dirs[dirs.len() - 1]
}

/// The equilibrium of an inextensible chain of equal links (`rest` directions, length `h` each) under gravity `g`:
/// each link's rotation from its rest direction.
///
/// Discretisation: the bend at joint j (the base of link j; joint 0 is the clamped root) is the curvature there times
/// the arc it stands for, half of each link beside it, so the integral of the curvature is taken by the midpoint rule.
/// Iteration: each joint's bend moves toward what the current shape's moment asks, relaxed by 1 / (1 + 2 x its gain),
/// the gain being how strongly that moment answers the joint's own bend (the weight beyond it times its current lever,
/// over the joint's stiffness): large strengths converge instead of oscillating (a test keeps the result within 0.03
/// of the length of a 1000-iteration solve over the whole range).
fn solve_chain(rest: &[Vec3], h: f32, g: Vec3, strength: f32, ratio: f32, iterations: usize) -> Vec<Quat> {
    let links = rest.len();
    let total = h * links as f32;
    // Per joint: the curvature's factor over the arc it stands for, and its gain at the rest shape.
    let mut factor = Vec::with_capacity(links);
    let mut gain = Vec::with_capacity(links);
    for j in 0..links {
        let a = if j == 0 { 0.5 * h } else { h };
        let x = 1.0 - j as f32 / links as f32;
        let stiffness = (1.0 + (ratio - 1.0) * x * x) / ratio;
        let f = strength * a / (total * total * stiffness);
        gain.push(f * x * (0.5 * x * total));
        factor.push(f);
    }
    let mut bends = vec![Vec3::ZERO; links]; // per joint: axis x angle
    let mut turns = vec![Quat::IDENTITY; links];
    let mut pos = vec![Vec3::ZERO; links + 1];
    for (j, d) in rest.iter().enumerate() {
        pos[j + 1] = pos[j] + *d * h;
    }
    let mut suffix_m = vec![0.0f32; links + 1];
    let mut suffix_c = vec![Vec3::ZERO; links + 1];
    let m = 1.0 / links as f32;
    for _ in 0..iterations {
        // Weight beyond each joint: mass fractions and their centre, from the current shape.
        for j in (0..links).rev() {
            suffix_m[j] = suffix_m[j + 1] + m;
            suffix_c[j] = suffix_c[j + 1] + (pos[j] + pos[j + 1]) * (0.5 * m);
        }
        let mut change = 0.0f32;
        for j in 0..links {
            // Moment (over rho g L) of the weight beyond joint j about it, times the curvature's factor.
            let arm = suffix_c[j] - pos[j] * suffix_m[j];
            let target = arm.cross(g) * factor[j];
            // How strongly this moment answers a bend of this joint: the weight beyond times its lever.
            let answer = factor[j] * arm.length() + gain[j];
            let b = bends[j];
            let step = (target - b) / (1.0 + 2.0 * answer);
            bends[j] = b + step;
            change = change.max(step.length_squared());
        }
        // Settled: no joint turns by more than 1e-6 radians.
        let settled = change < 1e-12;
        // Rebuild from the root: each joint turns everything beyond it.
        let mut q = Quat::IDENTITY;
        for j in 0..links {
            let b = bends[j];
            let angle = b.length();
            if angle > 1e-12 {
                q = (Quat::from_axis_angle(b / angle, angle.min(std::f32::consts::PI)) * q).normalize();
            }
            turns[j] = q;
            pos[j + 1] = pos[j] + q * rest[j] * h;
        }
        if settled {
            break;
        }
    }
    turns
}

/// One pass over a guide's vertices (root excluded) against the scalp: with `margin`, those inside or nearer than it
/// are moved to `margin` outside along the closest point's normal (is it inside: the side of that normal). Returns
/// whether any moved, how many are inside and the deepest.
///
/// The distance to the scalp changes by at most the length of a segment along it, so a vertex whose predecessor is
/// farther from the scalp than the segment between them (plus the margin) is outside too and is not looked up: hair
/// away from the head costs one lookup, not one per vertex.
fn scan(p: &mut [Vec3], bvh: &Bvh, margin: Option<f32>) -> (bool, usize, f32) {
    let keep = margin.unwrap_or(0.0);
    let (mut moved, mut inside, mut worst) = (false, 0usize, 0.0f32);
    // A lower bound of how far outside the previous vertex is (the root sits on the scalp: none).
    let mut clear = f32::NEG_INFINITY;
    for k in 1..p.len() {
        let bound = clear - p[k].distance(p[k - 1]);
        if bound > keep {
            clear = bound;
            continue;
        }
        let Some(hit) = bvh.closest(p[k]) else {
            return (moved, inside, worst);
        };
        let side = (p[k] - hit.position).dot(hit.normal);
        if side < -1e-5 {
            inside += 1;
            worst = worst.max(hit.distance);
        }
        match margin {
            Some(m) if side < m => {
                p[k] = hit.position + hit.normal * m;
                moved = true;
                clear = f32::NEG_INFINITY;
            }
            _ => clear = if side > 0.0 { hit.distance } else { f32::NEG_INFINITY },
        }
    }
    (moved, inside, worst)
}

/// Push vertices out of the scalp (to `margin` outside), then restore segment lengths root to tip; until nothing moves.
/// Returns how many vertices are left inside and the deepest (none when a round moved nothing: every vertex inside,
/// or nearer than the margin, would have moved).
fn collide(p: &mut [Vec3], bvh: &Bvh, margin: f32) -> (usize, f32) {
    let lens: Vec<f32> = p.windows(2).map(|w| w[0].distance(w[1])).collect();
    for _ in 0..COLLISION_ROUNDS {
        if !scan(p, bvh, Some(margin)).0 {
            return (0, 0.0);
        }
        for k in 1..p.len() {
            let d = p[k] - p[k - 1];
            let len = d.length();
            if len > 0.0 {
                p[k] = p[k - 1] + d * (lens[k - 1] / len);
            }
        }
    }
    let (_, inside, worst) = scan(p, bvh, None);
    (inside, worst)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn horizontal(n: usize) -> Vec<Vec3> {
        (0..n).map(|k| Vec3::new(k as f32 / (n - 1) as f32, 0.0, 0.0)).collect()
    }

    #[test]
    fn gravity_keeps_segment_lengths_and_bends_down() {
        for strength in [0.5f32, 5.0, 100.0] {
            let mut p = horizontal(16);
            let before: Vec<f32> = p.windows(2).map(|w| w[0].distance(w[1])).collect();
            droop(&mut p, -Vec3::Y, strength, 4.0);
            let after: Vec<f32> = p.windows(2).map(|w| w[0].distance(w[1])).collect();
            for (a, b) in before.iter().zip(&after) {
                assert!((a - b).abs() <= 1e-4 * a, "strength {strength}: {a} -> {b}");
            }
            assert!(p.iter().all(|v| v.is_finite()));
            assert!(p[15].y < -0.05, "strength {strength}: the tip {:?} hangs", p[15]);
            assert!(
                p.windows(2).all(|w| w[1].y <= w[0].y + 1e-6),
                "it bends monotonically down"
            );
        }
        // Hanging straight down is already in equilibrium.
        let mut p: Vec<Vec3> = (0..8).map(|k| Vec3::new(0.0, -(k as f32), 0.0)).collect();
        let want = p.clone();
        droop(&mut p, -Vec3::Y, 10.0, 4.0);
        assert!(p.iter().zip(&want).all(|(a, b)| a.distance(*b) < 1e-5));
    }

    #[test]
    fn gravity_hardly_depends_on_the_control_point_count() {
        let tip = |n: usize| {
            let mut p = horizontal(n);
            droop(&mut p, -Vec3::Y, 3.0, 4.0);
            p[n - 1]
        };
        let (coarse, fine) = (tip(8), tip(64));
        assert!(
            coarse.distance(fine) < 0.01,
            "tip with 8 control points {coarse}, with 64 {fine}"
        );
        assert!(tip(16).distance(fine) < 0.005);
    }

    #[test]
    fn the_gravity_solve_converges_over_the_whole_strength_range() {
        for strength in [0.1f32, 1.0, 5.0, 20.0, 50.0, 100.0] {
            for ratio in [1.0f32, 4.0, 100.0] {
                let tip = |iterations| {
                    let mut p = horizontal(16);
                    droop_n(&mut p, -Vec3::Y, strength, ratio, iterations);
                    p[15]
                };
                let (used, settled) = (tip(GRAVITY_ITERATIONS), tip(1000));
                assert!(used.distance(settled) < 0.03, "strength {strength}, ratio {ratio}: tip after {GRAVITY_ITERATIONS} iterations {used}, settled {settled}");
            }
        }
    }

    #[test]
    fn cut_keeps_the_fraction_of_the_length() {
        let mut p = horizontal(9);
        cut(&mut p, 0.5);
        assert!((polyline_length(&p) - 0.5).abs() < 1e-6);
        assert!((p[8].x - 0.5).abs() < 1e-6 && p[0] == Vec3::ZERO);
    }

    #[test]
    fn comb_turns_toward_the_direction_and_keeps_lengths() {
        let mut p: Vec<Vec3> = (0..10).map(|k| Vec3::new(0.0, k as f32 * 0.1, 0.0)).collect();
        comb(&mut p, Vec3::Y, Vec3::new(1.0, -1.0, 0.0), 1.0, 0.3);
        assert!((polyline_length(&p) - 0.9).abs() < 1e-5);
        let last = (p[9] - p[8]).normalize();
        assert!(
            last.distance(Vec3::X) < 1e-4,
            "fully combed past the root blend: {last}"
        );
        let first = (p[1] - p[0]).normalize();
        assert!(first.dot(Vec3::Y) > 0.9, "the root keeps the normal: {first}");
    }
}
