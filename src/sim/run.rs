//! A simulation over frames: a baked scene (head frame) and its groom (with its animation) in; the simulated guide
//! points of any frame out, world space. The state starts at rest in the styled pose at `animation.start_frame` and
//! advances one frame (`dynamics.substeps` fixed sub-steps) at a time, each frame's groom (`animation::at_frame`: keyed
//! head motion, keyed dynamics fields) deciding its head transform and settings, so frame f is the same whatever range
//! asked for it: a range that starts later simulates the frames before it without rendering them, and going back
//! resets to the start. On the GPU (render/passes/simulate.rs) when a device is given, else on the CPU twin.

use super::{head_at, rest_pose, sdf};
use crate::groom::animation;
use crate::groom::schema::Groom;
use crate::groom::Scene;
use crate::render::context::{Gpu, GpuError};
use crate::render::passes::simulate::{SimUniforms, Simulate};
use crate::twin::simulate::{self as twin, Rest, Rigid, Sdf, SimParams, State};
use glam::Vec3;

/// A running simulation.
pub struct Simulation {
    base: Groom,
    /// The rest pose (head frame).
    pub rest: Rest,
    /// The scalp's field (head frame).
    pub sdf: Sdf,
    /// The state at [`Simulation::frame`] (read back from the GPU after every advance).
    pub state: State,
    start_frame: u32,
    frame: u32,
    head: Rigid,
    /// The scalp as baked (its node animation moves the head with the keys).
    mesh: crate::groom::mesh::Mesh,
    gpu: Option<Simulate>,
    /// Frames stepped since this simulation was made (each frame `dynamics.substeps` sub-steps; resets do not undo it).
    pub frames_stepped: u64,
}

impl Simulation {
    /// At rest at the groom's `animation.start_frame`; the field built from the scene's mesh. `gpu`: simulate on it.
    pub fn new(scene: &Scene, base: &Groom, gpu: Option<&Gpu>) -> Result<Simulation, GpuError> {
        let margin = base.dynamics.collision_margin;
        Self::with_field(
            scene,
            base,
            gpu,
            sdf::build(&scene.mesh, margin.max(0.05 * extent(&scene.mesh))),
        )
    }

    /// As [`Simulation::new`] with a field already built from the scene's mesh ([`sdf::build`]).
    pub fn with_field(scene: &Scene, base: &Groom, gpu: Option<&Gpu>, field: Sdf) -> Result<Simulation, GpuError> {
        let margin = base.dynamics.collision_margin;
        let rest = rest_pose(&scene.guides, &field, margin);
        let start_frame = base.animation.start_frame;
        let h = head_at(&scene.mesh, &animation::at_frame(base, start_frame), start_frame as f64);
        let state = State::at_rest(&rest, &h);
        let gpu_sim = gpu.map(|g| Simulate::new(g, &rest, &state, &field)).transpose()?;
        Ok(Simulation {
            base: base.clone(),
            rest,
            sdf: field,
            state,
            start_frame,
            frame: start_frame,
            head: h,
            mesh: scene.mesh.clone(),
            gpu: gpu_sim,
            frames_stepped: 0,
        })
    }

    /// The head at frame `f` of the groom's animation (keys and the scalp's node animation).
    pub fn head_of(&self, f: u32) -> Rigid {
        head_at(&self.mesh, &animation::at_frame(&self.base, f), f as f64)
    }

    /// The head the state is at.
    pub fn head(&self) -> Rigid {
        self.head
    }

    /// The frame the state is at.
    pub fn frame(&self) -> u32 {
        self.frame
    }

    /// Back to rest at the start frame.
    pub fn reset(&mut self, gpu: Option<&Gpu>) {
        self.head = self.head_of(self.start_frame);
        self.state = State::at_rest(&self.rest, &self.head);
        self.frame = self.start_frame;
        if let (Some(sim), Some(gpu)) = (&self.gpu, gpu) {
            sim.set_state(gpu, &self.state);
        }
    }

    /// One frame with the head moving to `to` under `params` (the viewer drives the head itself).
    pub fn step(&mut self, gpu: Option<&Gpu>, to: Rigid, params: &SimParams) -> Result<(), GpuError> {
        match (&self.gpu, gpu) {
            (Some(sim), Some(gpu)) => {
                sim.frame(
                    gpu,
                    &SimUniforms::new(params, &self.head, &to, &self.sdf, &self.rest, self.state.step),
                );
                self.state.step = self.state.step.wrapping_add(params.substeps.max(1));
            }
            _ => twin::frame(&mut self.state, &self.rest, &self.head, &to, &self.sdf, params),
        }
        self.head = to;
        Ok(())
    }

    /// Read the GPU's state into [`Simulation::state`] (nothing to read on the CPU twin); its positions.
    pub fn read_back(&mut self, gpu: &Gpu) -> Result<Vec<Vec3>, GpuError> {
        if let Some(sim) = &self.gpu {
            let (positions, previous) = sim.read(gpu)?;
            self.state.positions = positions;
            self.state.previous = previous;
        }
        Ok(self.state.positions.clone())
    }

    /// The simulated points of frame `f` (world space, guide-major). Frames at or before the start are the rest pose
    /// carried by that frame's head.
    pub fn advance_to(&mut self, gpu: Option<&Gpu>, f: u32) -> Result<Vec<Vec3>, GpuError> {
        if f <= self.start_frame {
            let h = self.head_of(f);
            return Ok(State::at_rest(&self.rest, &h).positions);
        }
        if f < self.frame {
            self.reset(gpu);
        }
        let stepped = self.frame < f;
        while self.frame < f {
            let next = self.frame + 1;
            let g = animation::at_frame(&self.base, next);
            self.step(gpu, head_at(&self.mesh, &g, next as f64), &SimParams::from_groom(&g))?;
            self.frame = next;
            self.frames_stepped += 1;
        }
        if let (true, Some(gpu)) = (stepped, gpu) {
            self.read_back(gpu)?;
        }
        Ok(self.state.positions.clone())
    }
}

fn extent(mesh: &crate::groom::mesh::Mesh) -> f32 {
    let (lo, hi) = mesh.bounds();
    (hi - lo).max_element().max(0.0)
}
