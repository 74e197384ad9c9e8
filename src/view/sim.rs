//! The viewer's live simulation: the baked scene, the groom on screen, the wall clock and the user's play, pause, step,
//! reset and head turns in; the simulated guides of the frame on screen (the scene posed by the head and the guides)
//! out, advanced at the groom's fixed step (`dynamics.substeps` sub-steps of `1 / (fps x substeps)` a frame) as fast
//! as the wall clock asks, on the renderer's device.
//!
//! The head is the groom's animation at the simulated frame (keyed `scalp.translate` / `scalp.rotate`, the scalp's glTF
//! node animation) turned by the user about the head's centre (yaw about the vertical, then pitch about the
//! horizontal): a turn takes effect as the simulation runs, so the roots never leave the scalp. The dynamics settings
//! are the groom's at that frame (keyable, edited live). A frame whose wall time needs more than [`MAX_FRAMES_PER_TICK`]
//! simulated frames runs that many and drops the rest (slower than real time, said in the panel).

use crate::groom::{animation, Groom, Scene};
use crate::render::Gpu;
use crate::sim::{self, run::Simulation, Rigid};
use crate::twin::simulate::{SimParams, State};
use glam::{Quat, Vec3};
use std::time::Instant;

/// Most simulated frames one window frame runs (the rest of the wall time is dropped).
pub const MAX_FRAMES_PER_TICK: u32 = 4;
/// Degrees the head turns per arrow-key press.
pub const TURN_DEG_PER_KEY: f32 = 10.0;
/// Degrees the head turns per point of Shift+drag.
pub const TURN_DEG_PER_POINT: f32 = 0.4;
/// The head's pitch turn is kept within this many degrees.
pub const MAX_PITCH_DEG: f32 = 80.0;

/// A running simulation in the viewer.
pub struct LiveSim {
    sim: Simulation,
    /// Advancing with the wall clock.
    pub playing: bool,
    /// The frame the state is at.
    pub frame: u32,
    /// The first frame (`animation.start_frame`): the rest pose.
    pub start_frame: u32,
    /// The user's head turn: yaw and pitch, degrees.
    pub turn_deg: [f32; 2],
    /// The head's centre in its own frame (the scalp's bounds' centre): what a turn turns about.
    pivot: Vec3,
    last_tick: Option<Instant>,
    carry_s: f64,
    /// Simulated seconds per wall second over the last tick while playing (1: real time).
    pub speed: f64,
    /// The state's positions (world space), read back after every step.
    pub points: Vec<Vec3>,
}

impl LiveSim {
    /// At rest at the groom's `animation.start_frame`, on `gpu` (the CPU twin without one).
    pub fn new(scene: &Scene, groom: &Groom, gpu: Option<&Gpu>) -> anyhow::Result<LiveSim> {
        let sim = Simulation::new(scene, groom, gpu)?;
        let (lo, hi) = scene.mesh.bounds();
        let points = sim.state.positions.clone();
        Ok(LiveSim {
            start_frame: groom.animation.start_frame,
            frame: groom.animation.start_frame,
            sim,
            playing: false,
            turn_deg: [0.0, 0.0],
            pivot: (lo + hi) * 0.5,
            last_tick: None,
            carry_s: 0.0,
            speed: 0.0,
            points,
        })
    }

    /// The head at frame `f`: the groom's animation there, turned by the user about the head's centre.
    pub fn head_at(&self, scene: &Scene, groom: &Groom, f: u32) -> Rigid {
        let animated = sim::head_at(&scene.mesh, &animation::at_frame(groom, f), f as f64);
        turned(&animated, self.pivot, self.turn_deg)
    }

    /// The head the state is at.
    pub fn head(&self) -> Rigid {
        self.sim.head()
    }

    /// One frame: the head moves to frame `frame + 1`'s (with the turn as it is now) under that frame's settings.
    pub fn step(&mut self, gpu: Option<&Gpu>, scene: &Scene, groom: &Groom) -> anyhow::Result<()> {
        let next = self.frame + 1;
        let g = animation::at_frame(groom, next);
        let to = self.head_at(scene, groom, next);
        self.sim.step(gpu, to, &SimParams::from_groom(&g))?;
        self.frame = next;
        self.points = match gpu {
            Some(gpu) => self.sim.read_back(gpu)?,
            None => self.sim.state.positions.clone(),
        };
        Ok(())
    }

    /// Advance with the wall clock (`now`) while playing; the frames run (0 when paused or not yet due).
    pub fn tick(&mut self, gpu: Option<&Gpu>, scene: &Scene, groom: &Groom, now: Instant) -> anyhow::Result<u32> {
        let last = self.last_tick.replace(now);
        if !self.playing {
            return Ok(0);
        }
        let fps = groom.dynamics.fps.max(1.0) as f64;
        // A stall (a bake, a slow frame) never asks for more than a quarter second at once.
        let wall = last.map_or(0.0, |l| now.duration_since(l).as_secs_f64()).min(0.25);
        self.carry_s += wall;
        let due = (self.carry_s * fps).floor() as u32;
        let run = due.min(MAX_FRAMES_PER_TICK);
        if due > run {
            self.carry_s = 0.0;
        } else {
            self.carry_s -= run as f64 / fps;
        }
        for _ in 0..run {
            self.step(gpu, scene, groom)?;
        }
        if wall > 0.0 {
            self.speed = run as f64 / fps / wall;
        }
        Ok(run)
    }

    /// Play or pause (a paused simulation holds its state exactly).
    pub fn set_playing(&mut self, on: bool) {
        self.playing = on;
        self.carry_s = 0.0;
        self.last_tick = None;
        if !on {
            self.speed = 0.0;
        }
    }

    /// Back to rest at the start frame, the head straight (the user's turn undone).
    pub fn reset(&mut self, gpu: Option<&Gpu>) {
        self.sim.reset(gpu);
        self.frame = self.start_frame;
        self.turn_deg = [0.0, 0.0];
        self.carry_s = 0.0;
        self.points = self.sim.state.positions.clone();
    }

    /// Turn the head by (`yaw`, `pitch`) degrees more (pitch kept within [`MAX_PITCH_DEG`]).
    pub fn turn(&mut self, yaw_deg: f32, pitch_deg: f32) {
        let yaw = (self.turn_deg[0] + yaw_deg + 180.0).rem_euclid(360.0) - 180.0;
        let pitch = (self.turn_deg[1] + pitch_deg).clamp(-MAX_PITCH_DEG, MAX_PITCH_DEG);
        self.turn_deg = [yaw, pitch];
    }

    /// The farthest any guide point is from the rest pose carried by the head the state is at (0 at rest).
    pub fn offset_from_rest(&self) -> f32 {
        let rest = State::at_rest(&self.sim.rest, &self.sim.head()).positions;
        rest.iter()
            .zip(&self.points)
            .map(|(a, b)| (*a - *b).length())
            .fold(0.0, f32::max)
    }

    /// A digest of the state's positions (bit for bit): equal digests, equal read-backs.
    pub fn digest(&self) -> u64 {
        fnv(self
            .points
            .iter()
            .flat_map(|p| p.to_array())
            .flat_map(|x| x.to_bits().to_le_bytes()))
    }

    /// The scene on screen: `scene` (head frame) posed by the state's head, with the simulated guides.
    pub fn posed(&self, scene: &Scene, groom: &Groom) -> Scene {
        sim::pose(scene, groom, &self.sim.head(), Some(&self.points))
    }
}

/// `head` turned about its centre (`pivot`, head frame) by yaw about +Y, then pitch about +X (world axes).
pub fn turned(head: &Rigid, pivot: Vec3, turn_deg: [f32; 2]) -> Rigid {
    if turn_deg == [0.0, 0.0] {
        return *head;
    }
    let u =
        (Quat::from_rotation_y(turn_deg[0].to_radians()) * Quat::from_rotation_x(turn_deg[1].to_radians())).normalize();
    let centre = head.point(pivot);
    Rigid {
        rotation: (u * head.rotation).normalize(),
        translation: u * (head.translation - centre) + centre,
    }
}

/// FNV-1a of some bytes.
pub fn fnv(bytes: impl IntoIterator<Item = u8>) -> u64 {
    bytes.into_iter().fold(0xcbf2_9ce4_8422_2325, |h, b| {
        (h ^ b as u64).wrapping_mul(0x0100_0000_01b3)
    })
}
