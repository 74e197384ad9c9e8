//! glTF node animation: a parsed glTF (its nodes, animations and buffers), the scalp's mesh instances and the groom's
//! `scalp.animation` pick in; the head's rigid motion out (rotation and translation relative to the mesh as loaded, at
//! any time in seconds), every channel checked before it is kept.
//!
//! The head moves as one rigid body, so only what moves every mesh instance alike is played: translation and rotation
//! channels on nodes that are ancestors (or the node itself) of every instance of the scalp's meshes. A channel on a
//! node that carries no instance (a camera, a light) is ignored; one that carries only some instances, a scale that
//! changes, or a non-uniform scale above an animated node (the head would shear) is refused. Morph-target weights are
//! ignored (comb reads no morph targets).
//!
//! Interpolation as glTF 2.0 defines it: STEP holds a key until the next, LINEAR lerps translations and slerps
//! rotations, CUBICSPLINE is the cubic Hermite spline of its in-tangents, values and out-tangents (rotations normalized
//! afterwards); before the first key and after the last a channel holds. The motion at time `t` is
//! `W(t) W(rest)^-1`, W the product of the node transforms from the scene root to the deepest animated node, the rest
//! transforms being the nodes' own (what the mesh was loaded with), so at any time the mesh as loaded, carried by the
//! motion, is the mesh the glTF poses at that time.

use glam::{DMat3, DMat4, DQuat, DVec3};

/// How the groom picks an animation (`scalp.animation`).
pub fn describe_pick() -> &'static str {
    "`first` (the file's first animation, if it has any), `none`, an index (0, 1, ...) or an animation's name"
}

/// What a channel animates.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Path {
    Translation,
    Rotation,
}

/// How a channel moves between keys.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Interpolation {
    /// Hold each key until the next.
    Step,
    /// Lerp (translations), slerp (rotations).
    Linear,
    /// Cubic Hermite spline through the keys with their tangents.
    CubicSpline,
}

/// One checked channel: key times (strictly increasing, seconds) and values (for CUBICSPLINE three a key: in-tangent,
/// value, out-tangent), rotations as (x, y, z, w).
#[derive(Clone, Debug)]
struct Channel {
    /// The animated node's place in [`NodeAnimation::chain`].
    link: usize,
    path: Path,
    interpolation: Interpolation,
    times: Vec<f64>,
    values: Vec<[f64; 4]>,
}

/// One node from the scene root to the deepest animated node: its rest transform, as TRS where it is animated.
#[derive(Clone, Debug)]
struct Link {
    translation: DVec3,
    rotation: DQuat,
    scale: DVec3,
    /// The rest matrix (the node's own `matrix` or its TRS).
    matrix: DMat4,
}

/// The head's motion from one glTF animation.
#[derive(Clone, Debug)]
pub struct NodeAnimation {
    /// The animation's name in the file (or `animation N` where it has none).
    pub name: String,
    /// Its index in the file.
    pub index: usize,
    /// Root to the deepest animated node.
    chain: Vec<Link>,
    channels: Vec<Channel>,
    rest_inverse: DMat4,
    /// The first and last key times, seconds.
    pub span_s: (f64, f64),
}

/// A rigid motion: `p' = rotation * p + translation`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Motion {
    /// Rotation.
    pub rotation: DQuat,
    /// Translation.
    pub translation: DVec3,
}

impl NodeAnimation {
    /// The head's motion at `t` seconds, relative to the mesh as loaded.
    pub fn motion_at(&self, t: f64) -> Motion {
        let mut pose: Vec<(DVec3, DQuat)> = self.chain.iter().map(|l| (l.translation, l.rotation)).collect();
        let mut animated = vec![false; self.chain.len()];
        for c in &self.channels {
            let v = c.sample(t);
            animated[c.link] = true;
            match c.path {
                Path::Translation => pose[c.link].0 = DVec3::new(v[0], v[1], v[2]),
                Path::Rotation => pose[c.link].1 = quat(v),
            }
        }
        let world = self
            .chain
            .iter()
            .zip(&pose)
            .zip(&animated)
            .fold(DMat4::IDENTITY, |m, ((link, (t, r)), moved)| {
                m * if *moved {
                    DMat4::from_scale_rotation_translation(link.scale, *r, *t)
                } else {
                    link.matrix
                }
            });
        let d = world * self.rest_inverse;
        let linear = DMat3::from_mat4(d);
        // Rigid by construction (checked at load): the columns are orthonormal up to rounding.
        let rotation = DQuat::from_mat3(&orthonormalize(linear)).normalize();
        Motion {
            rotation,
            translation: d.w_axis.truncate(),
        }
    }
}

/// The nearest rotation to an almost orthonormal matrix (Gram-Schmidt), so rounding never turns into scale.
fn orthonormalize(m: DMat3) -> DMat3 {
    let x = m.x_axis.normalize_or_zero();
    let y = (m.y_axis - x * x.dot(m.y_axis)).normalize_or_zero();
    let z = x.cross(y);
    DMat3::from_cols(x, y, z)
}

fn quat(v: [f64; 4]) -> DQuat {
    let q = DQuat::from_xyzw(v[0], v[1], v[2], v[3]);
    let len = q.length();
    if len > 0.0 {
        q / len
    } else {
        DQuat::IDENTITY
    }
}

impl Channel {
    /// The channel's value at `t` seconds (held before the first key and after the last).
    fn sample(&self, t: f64) -> [f64; 4] {
        let n = self.times.len();
        let value = |k: usize| match self.interpolation {
            Interpolation::CubicSpline => self.values[3 * k + 1],
            _ => self.values[k],
        };
        if n == 1 || t <= self.times[0] {
            return value(0);
        }
        if t >= self.times[n - 1] {
            return value(n - 1);
        }
        // The last key at or before t.
        let k = self.times.partition_point(|&x| x <= t) - 1;
        let (t0, t1) = (self.times[k], self.times[k + 1]);
        let u = (t - t0) / (t1 - t0);
        let (a, b) = (value(k), value(k + 1));
        match self.interpolation {
            Interpolation::Step => a,
            Interpolation::Linear => match self.path {
                Path::Translation => lerp4(a, b, u),
                Path::Rotation => {
                    let (qa, mut qb) = (quat(a), quat(b));
                    if qa.dot(qb) < 0.0 {
                        qb = -qb;
                    }
                    qa.slerp(qb, u).normalize().to_array()
                }
            },
            Interpolation::CubicSpline => {
                let dt = t1 - t0;
                let out_a = self.values[3 * k + 2];
                let in_b = self.values[3 * (k + 1)];
                let (u2, u3) = (u * u, u * u * u);
                let h = [
                    2.0 * u3 - 3.0 * u2 + 1.0,
                    (u3 - 2.0 * u2 + u) * dt,
                    -2.0 * u3 + 3.0 * u2,
                    (u3 - u2) * dt,
                ];
                let mut v = [0.0; 4];
                for (i, slot) in v.iter_mut().enumerate() {
                    *slot = h[0] * a[i] + h[1] * out_a[i] + h[2] * b[i] + h[3] * in_b[i];
                }
                match self.path {
                    Path::Translation => v,
                    Path::Rotation => quat(v).to_array(),
                }
            }
        }
    }
}

fn lerp4(a: [f64; 4], b: [f64; 4], u: f64) -> [f64; 4] {
    std::array::from_fn(|i| a[i] + (b[i] - a[i]) * u)
}

/// Which animation `pick` names in a file of `names` (each `None` where unnamed): `Ok(None)` for `none`, or for
/// `first` in a file without animations.
fn choose(pick: &str, names: &[Option<&str>]) -> Result<Option<usize>, String> {
    let listed = || {
        if names.is_empty() {
            "the file has no animations".to_string()
        } else {
            let all: Vec<String> = names
                .iter()
                .enumerate()
                .map(|(i, n)| match n {
                    Some(n) => format!("{i} `{n}`"),
                    None => format!("{i} (unnamed)"),
                })
                .collect();
            format!("the file's animations: {}", all.join(", "))
        }
    };
    match pick {
        "none" => Ok(None),
        "first" => Ok((!names.is_empty()).then_some(0)),
        _ => {
            if let Ok(i) = pick.parse::<usize>() {
                if i < names.len() {
                    return Ok(Some(i));
                }
                return Err(format!(
                    "scalp.animation = \"{pick}\": no animation {i} ({}); allowed: {}",
                    listed(),
                    describe_pick()
                ));
            }
            names.iter().position(|n| *n == Some(pick)).map(Some).ok_or_else(|| {
                format!(
                    "scalp.animation = \"{pick}\": no animation of that name ({}); allowed: {}",
                    listed(),
                    describe_pick()
                )
            })
        }
    }
}

/// The parent of every node reachable from the scenes comb loads (the default scene, else every scene).
fn parents(doc: &gltf::Document) -> Vec<Option<usize>> {
    let mut parent = vec![None; doc.nodes().len()];
    let scenes: Vec<gltf::Scene> = match doc.default_scene() {
        Some(s) => vec![s],
        None => doc.scenes().collect(),
    };
    // The mesh loader has already refused cycles and shared children: every node here has one parent.
    let mut stack: Vec<gltf::Node> = scenes.iter().flat_map(|s| s.nodes()).collect();
    let mut seen = vec![false; doc.nodes().len()];
    while let Some(node) = stack.pop() {
        if std::mem::replace(&mut seen[node.index()], true) {
            continue;
        }
        for child in node.children() {
            parent[child.index()] = Some(node.index());
            stack.push(child);
        }
    }
    parent
}

/// Root-first chain of node indices ending at `node`.
fn chain_to(node: usize, parent: &[Option<usize>]) -> Vec<usize> {
    let mut chain = vec![node];
    let mut at = node;
    while let Some(p) = parent[at] {
        if chain.len() > parent.len() {
            break;
        }
        chain.push(p);
        at = p;
    }
    chain.reverse();
    chain
}

fn node_name(node: &gltf::Node) -> String {
    match node.name() {
        Some(n) => format!("node {} `{n}`", node.index()),
        None => format!("node {}", node.index()),
    }
}

/// An accessor's (component type, dimensions, normalized).
pub type AccessorKind = (gltf::accessor::DataType, gltf::accessor::Dimensions, bool);

/// The mesh loader's accessor check: the accessor, its role in messages, the kinds allowed.
pub type CheckAccessor<'f> = dyn Fn(&gltf::Accessor, &str, &[AccessorKind]) -> Result<(), String> + 'f;

/// Read the animation `pick` names, for the scalp whose mesh instances are the nodes `instances`. `Ok(None)`: nothing
/// to play (`none`, no animation, or one that moves no node above the scalp). `check` is the mesh loader's accessor
/// check (type and bounds) with the accessor's role in its messages.
pub fn read(
    doc: &gltf::Document,
    buffers: &[Vec<u8>],
    instances: &[usize],
    pick: &str,
    check: &CheckAccessor,
) -> Result<Option<NodeAnimation>, String> {
    use gltf::accessor::{DataType, Dimensions};
    let names: Vec<Option<&str>> = doc.animations().map(|a| a.name()).collect();
    let Some(index) = choose(pick, &names)? else {
        return Ok(None);
    };
    let anim = doc.animations().nth(index).expect("chosen among them");
    let anim_name = anim
        .name()
        .map(str::to_string)
        .unwrap_or_else(|| format!("animation {index}"));
    let parent = parents(doc);
    let chains: Vec<Vec<usize>> = instances.iter().map(|&n| chain_to(n, &parent)).collect();
    let on_every = |node: usize| chains.iter().all(|c| c.contains(&node));
    let on_some = |node: usize| chains.iter().any(|c| c.contains(&node));
    // Each kept channel with its node's index (its place in the chain is set once the chain is known).
    let mut kept: Vec<(usize, Channel)> = Vec::new();
    let mut seen_targets: Vec<(usize, gltf::animation::Property)> = Vec::new();
    for (ci, channel) in anim.channels().enumerate() {
        let node = channel.target().node();
        let property = channel.target().property();
        let what = match property {
            gltf::animation::Property::Translation => "translation",
            gltf::animation::Property::Rotation => "rotation",
            gltf::animation::Property::Scale => "scale",
            gltf::animation::Property::MorphTargetWeights => "weights",
        };
        let at = |m: String| {
            format!(
                "animation `{anim_name}` ({index}) channel {ci} ({what} of {}): {m}",
                node_name(&node)
            )
        };
        if seen_targets.contains(&(node.index(), property)) {
            return Err(at(
                "a second channel for the same node and path (glTF allows one per animation)".into(),
            ));
        }
        seen_targets.push((node.index(), property));
        if property == gltf::animation::Property::MorphTargetWeights || !on_some(node.index()) {
            continue;
        }
        if !on_every(node.index()) {
            return Err(at(
                "it moves only some of the scalp's mesh instances; comb moves the head as one rigid body (animate a node above all of them)"
                    .into(),
            ));
        }
        if let gltf::scene::Transform::Matrix { .. } = node.transform() {
            return Err(at(
                "the node has a matrix, which glTF does not allow an animation to target".into(),
            ));
        }
        let sampler = channel.sampler();
        let interpolation = match sampler.interpolation() {
            gltf::animation::Interpolation::Step => Interpolation::Step,
            gltf::animation::Interpolation::Linear => Interpolation::Linear,
            gltf::animation::Interpolation::CubicSpline => Interpolation::CubicSpline,
        };
        let input = sampler.input();
        check(
            &input,
            "the sampler's input (key times)",
            &[(DataType::F32, Dimensions::Scalar, false)],
        )
        .map_err(&at)?;
        let output = sampler.output();
        let out_types: &[AccessorKind] = match property {
            gltf::animation::Property::Rotation => &[
                (DataType::F32, Dimensions::Vec4, false),
                (DataType::I8, Dimensions::Vec4, true),
                (DataType::U8, Dimensions::Vec4, true),
                (DataType::I16, Dimensions::Vec4, true),
                (DataType::U16, Dimensions::Vec4, true),
            ],
            _ => &[(DataType::F32, Dimensions::Vec3, false)],
        };
        check(&output, "the sampler's output (values)", out_types).map_err(&at)?;
        let per_key = if interpolation == Interpolation::CubicSpline {
            3
        } else {
            1
        };
        let keys = input.count();
        if keys == 0 {
            return Err(at(format!("sampler {} has no key times", sampler.index())));
        }
        if output.count() != keys * per_key {
            return Err(at(format!(
                "sampler {} has {keys} key times but {} output values ({:?} needs {})",
                sampler.index(),
                output.count(),
                sampler.interpolation(),
                if per_key == 3 {
                    format!("3 a key: {}", 3 * keys)
                } else {
                    format!("one a key: {keys}")
                }
            )));
        }
        if interpolation == Interpolation::CubicSpline && keys < 2 {
            return Err(at(format!(
                "sampler {}: CUBICSPLINE needs at least 2 keys",
                sampler.index()
            )));
        }
        let reader = channel.reader(|b| buffers.get(b.index()).map(|d| &d[..]));
        let times: Vec<f64> = reader
            .read_inputs()
            .ok_or_else(|| at("the key times cannot be read".into()))?
            .map(f64::from)
            .collect();
        for (i, &t) in times.iter().enumerate() {
            if !t.is_finite() || t < 0.0 {
                return Err(at(format!("key time {i} is {t}: times are finite seconds >= 0")));
            }
            if i > 0 && t <= times[i - 1] {
                return Err(at(format!(
                    "key time {i} ({t} s) is not after key time {} ({} s): times must increase",
                    i - 1,
                    times[i - 1]
                )));
            }
        }
        use gltf::animation::util::ReadOutputs;
        let values: Vec<[f64; 4]> = match reader
            .read_outputs()
            .ok_or_else(|| at("the values cannot be read".into()))?
        {
            ReadOutputs::Translations(t) => t.map(|v| [v[0] as f64, v[1] as f64, v[2] as f64, 0.0]).collect(),
            ReadOutputs::Scales(s) => s.map(|v| [v[0] as f64, v[1] as f64, v[2] as f64, 0.0]).collect(),
            ReadOutputs::Rotations(r) => r.into_f32().map(|v| v.map(f64::from)).collect(),
            ReadOutputs::MorphTargetWeights(_) => continue,
        };
        for (i, v) in values.iter().enumerate() {
            let shown = if property == gltf::animation::Property::Rotation {
                format!("({}, {}, {}, {})", v[0], v[1], v[2], v[3])
            } else {
                format!("({}, {}, {})", v[0], v[1], v[2])
            };
            if v.iter().any(|x| !x.is_finite()) {
                return Err(at(format!("output value {i} is {shown}: values must be finite")));
            }
            let is_value = per_key == 1 || i % 3 == 1;
            if property == gltf::animation::Property::Rotation && is_value && quat_len(v) < 1e-6 {
                return Err(at(format!(
                    "output value {i} is {shown}: a rotation needs a non-zero quaternion"
                )));
            }
        }
        if property == gltf::animation::Property::Scale {
            // A rigid head: a scale channel may only hold the node's own scale.
            let (_, _, rest) = node.transform().decomposed();
            let moved = values
                .iter()
                .enumerate()
                .filter(|(i, _)| per_key == 1 || i % 3 == 1)
                .find(|(_, v)| (0..3).any(|k| (v[k] - rest[k] as f64).abs() > 1e-6 * (rest[k] as f64).abs().max(1.0)));
            if let Some((i, v)) = moved {
                return Err(at(format!(
                    "output value {i} scales the node to ({}, {}, {}), its rest scale is ({}, {}, {}); comb's head is rigid (translation and rotation channels only)",
                    v[0], v[1], v[2], rest[0], rest[1], rest[2]
                )));
            }
            continue;
        }
        let path = match property {
            gltf::animation::Property::Rotation => Path::Rotation,
            _ => Path::Translation,
        };
        kept.push((
            node.index(),
            Channel {
                link: 0,
                path,
                interpolation,
                times,
                values,
            },
        ));
    }
    if kept.is_empty() {
        return Ok(None);
    }
    // Every kept node is on every instance's chain, so on the first one: the chain runs to the deepest of them.
    let first = &chains[0];
    let depth = kept
        .iter()
        .filter_map(|(n, _)| first.iter().position(|c| c == n))
        .max()
        .expect("kept channels are on the chain");
    let nodes: Vec<gltf::Node> = first[..=depth]
        .iter()
        .map(|&i| doc.nodes().nth(i).expect("a node index of the file"))
        .collect();
    let chain: Vec<Link> = nodes
        .iter()
        .map(|n| {
            let (t, r, s) = n.transform().decomposed();
            Link {
                translation: DVec3::from(t.map(f64::from)),
                rotation: quat(r.map(f64::from)),
                scale: DVec3::from(s.map(f64::from)),
                matrix: DMat4::from_cols_array_2d(&n.transform().matrix().map(|c| c.map(f64::from))),
            }
        })
        .collect();
    // Above the deepest animated node a non-uniform scale (or a shear) would turn a rotation below it into a shear.
    let above = chain[..depth].iter().fold(DMat4::IDENTITY, |m, l| m * l.matrix);
    let lin = DMat3::from_mat4(above);
    let gram = lin.transpose() * lin;
    let s2 = (gram.x_axis.x + gram.y_axis.y + gram.z_axis.z) / 3.0;
    let off = (gram - DMat3::from_diagonal(DVec3::splat(s2))).to_cols_array();
    if s2 <= 0.0 || off.iter().any(|x| x.abs() > 1e-5 * s2) {
        return Err(format!(
            "animation `{anim_name}` ({index}): the nodes above {} scale it non-uniformly (or shear it), so its motion would not be rigid; comb's head is rigid",
            node_name(&nodes[depth])
        ));
    }
    let rest = chain.iter().fold(DMat4::IDENTITY, |m, l| m * l.matrix);
    if rest.determinant().abs() < 1e-300 || !rest.is_finite() {
        return Err(format!(
            "animation `{anim_name}` ({index}): the rest transform of {} is singular",
            node_name(&nodes[depth])
        ));
    }
    let channels: Vec<Channel> = kept
        .into_iter()
        .map(|(n, c)| Channel {
            link: first.iter().position(|x| *x == n).expect("on the chain"),
            ..c
        })
        .collect();
    let span_s = channels.iter().fold((f64::MAX, f64::MIN), |(lo, hi), c| {
        (lo.min(c.times[0]), hi.max(c.times[c.times.len() - 1]))
    });
    Ok(Some(NodeAnimation {
        name: anim_name,
        index,
        chain,
        channels,
        rest_inverse: rest.inverse(),
        span_s,
    }))
}

fn quat_len(v: &[f64; 4]) -> f64 {
    (v[0] * v[0] + v[1] * v[1] + v[2] * v[2] + v[3] * v[3]).sqrt()
}

/// The time a frame is played at: frame `f` at `f / fps` seconds, as Blender's glTF exporter writes frame f at f / fps
/// (its scene frame rate; comb's is `dynamics.fps`).
pub fn seconds(frame: f64, fps: f32) -> f64 {
    frame / (fps as f64).max(1e-9)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn channel(interpolation: Interpolation, path: Path, times: &[f64], values: &[[f64; 4]]) -> Channel {
        Channel {
            link: 0,
            path,
            interpolation,
            times: times.to_vec(),
            values: values.to_vec(),
        }
    }

    #[test]
    fn step_linear_and_cubic_follow_the_gltf_definitions() {
        let v = [[0.0, 0.0, 0.0, 0.0], [2.0, 4.0, 6.0, 0.0]];
        let step = channel(Interpolation::Step, Path::Translation, &[1.0, 2.0], &v);
        assert_eq!(step.sample(1.5), v[0]);
        assert_eq!(step.sample(2.0), v[1]);
        assert_eq!(step.sample(0.0), v[0], "held before the first key");
        let lin = channel(Interpolation::Linear, Path::Translation, &[1.0, 2.0], &v);
        assert_eq!(lin.sample(1.25), [0.5, 1.0, 1.5, 0.0]);
        assert_eq!(lin.sample(9.0), v[1], "held after the last key");
        // Cubic: zero tangents give the smoothstep between the values; tangents change the middle.
        let z = [0.0; 4];
        let cubic = channel(
            Interpolation::CubicSpline,
            Path::Translation,
            &[0.0, 1.0],
            &[z, v[0], z, z, v[1], z],
        );
        let s = cubic.sample(0.25);
        let ease = 3.0 * 0.0625 - 2.0 * 0.015625;
        assert!((s[0] - 2.0 * ease).abs() < 1e-12, "{s:?}");
        let slope = [1.0, 0.0, 0.0, 0.0];
        let tangent = channel(
            Interpolation::CubicSpline,
            Path::Translation,
            &[0.0, 2.0],
            &[z, z, slope, z, z, z],
        );
        // h1 = (u^3 - 2u^2 + u) dt at u = 0.5, dt = 2.
        assert!((tangent.sample(1.0)[0] - 0.25).abs() < 1e-12);
        // Slerp: halfway between identity and 90 degrees about Y is 45 degrees.
        let q90 = DQuat::from_rotation_y(std::f64::consts::FRAC_PI_2).to_array();
        let rot = channel(
            Interpolation::Linear,
            Path::Rotation,
            &[0.0, 1.0],
            &[DQuat::IDENTITY.to_array(), q90],
        );
        let half = quat(rot.sample(0.5));
        let (axis, angle) = half.to_axis_angle();
        assert!((angle - std::f64::consts::FRAC_PI_4).abs() < 1e-12 && (axis.y - 1.0).abs() < 1e-12);
    }

    #[test]
    fn the_pick_is_first_none_an_index_or_a_name() {
        let names = [Some("Walk"), None, Some("Turn")];
        assert_eq!(choose("first", &names), Ok(Some(0)));
        assert_eq!(choose("first", &[]), Ok(None));
        assert_eq!(choose("none", &names), Ok(None));
        assert_eq!(choose("1", &names), Ok(Some(1)));
        assert_eq!(choose("Turn", &names), Ok(Some(2)));
        let e = choose("7", &names).unwrap_err();
        assert!(e.contains("no animation 7") && e.contains("2 `Turn`"), "{e}");
        let e = choose("Run", &names).unwrap_err();
        assert!(e.contains("\"Run\"") && e.contains("0 `Walk`"), "{e}");
        assert!(choose("0", &[]).unwrap_err().contains("has no animations"));
    }
}
