//! The frame's pass clock: each pass's encoding in, the pass submitted and its time out.
//!
//! With timestamp queries the passes are submitted back to back, never waited for one by one,
//! so a driver may overlap one pass's vertex work and setup with the previous pass's
//! rasterization and the GPU does not idle for a CPU round trip after each pass (on lavapipe,
//! where dependent passes serialize anyway, the frame measured the same either way). Each pass writes a timestamp at its start and its end; its time runs from the end
//! of the previous pass, or from its own start when the CPU waited for the GPU in between (a
//! readback, an occlusion query), to its own end, so the times add up to the frame's GPU time.
//! Without timestamp queries each pass is waited for and timed by the wall clock.

use super::context::{Gpu, GpuError};
use super::pipeline::CompileLog;
use std::sync::atomic::Ordering;
use std::time::Instant;

/// Timestamps per frame (two per pass): enough for the exact method peeling 1,024 layers.
const CAPACITY: u32 = wgpu::QUERY_SET_MAX_QUERIES;

/// A pass's time: measured on the wall clock already, or the index of its timestamps (filled in by [`Timeline::finish`]).
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum PassClock {
    /// Milliseconds, wall clock.
    Wall(f64),
    /// Index of the pass's marks.
    Mark(usize),
}

struct Mark {
    begin: u32,
    end: u32,
    /// The CPU waited for the GPU since the previous pass: this pass's clock starts at its own start.
    restart: bool,
    /// Pipelines built while encoding (CPU time that delayed the submission), subtracted.
    compile_ms: f64,
}

/// One renderer's timestamp queries, reused frame after frame.
pub struct Timeline {
    queries: Option<(wgpu::QuerySet, wgpu::Buffer)>,
    marks: Vec<Mark>,
    waits_seen: u64,
}

impl Timeline {
    /// Timestamp queries when the device has them.
    pub fn new(gpu: &Gpu) -> Timeline {
        let queries = gpu.timestamps.then(|| {
            let set = gpu.device.create_query_set(&wgpu::QuerySetDescriptor {
                label: Some("comb.timeline"),
                ty: wgpu::QueryType::Timestamp,
                count: CAPACITY,
            });
            let resolve = gpu.device.create_buffer(&wgpu::BufferDescriptor {
                label: Some("comb.timeline.resolve"),
                size: CAPACITY as u64 * 8,
                usage: wgpu::BufferUsages::QUERY_RESOLVE | wgpu::BufferUsages::COPY_SRC,
                mapped_at_creation: false,
            });
            (set, resolve)
        });
        Timeline {
            queries,
            marks: Vec::new(),
            waits_seen: 0,
        }
    }

    /// Start a frame.
    pub fn begin_frame(&mut self, gpu: &Gpu) {
        self.marks.clear();
        self.waits_seen = gpu.waits.load(Ordering::Relaxed);
    }

    /// Encode, submit and clock one pass (waited for and wall-timed when there are no timestamps left).
    pub fn run(
        &mut self,
        gpu: &Gpu,
        compiles: &CompileLog,
        name: &str,
        encode: impl FnOnce(&mut wgpu::CommandEncoder),
    ) -> PassClock {
        let t = Instant::now();
        let (_, compiled_before) = compiles.snapshot();
        let mut enc = gpu
            .device
            .create_command_encoder(&wgpu::CommandEncoderDescriptor { label: Some(name) });
        let index = self.marks.len() as u32 * 2;
        let set = self
            .queries
            .as_ref()
            .map(|(set, _)| set)
            .filter(|_| index + 2 <= CAPACITY);
        if let Some(set) = set {
            stamp(&mut enc, set, index);
        }
        encode(&mut enc);
        if let Some(set) = set {
            stamp(&mut enc, set, index + 1);
        }
        gpu.queue.submit([enc.finish()]);
        let compile_ms = compiles.snapshot().1 - compiled_before;
        if set.is_none() {
            gpu.wait();
            self.waits_seen = gpu.waits.load(Ordering::Relaxed);
            // Pipelines built on first use are reported as the frame's `compile` pass, not as this pass.
            return PassClock::Wall(t.elapsed().as_secs_f64() * 1e3 - compile_ms);
        }
        let waits = gpu.waits.load(Ordering::Relaxed);
        self.marks.push(Mark {
            begin: index,
            end: index + 1,
            restart: self.marks.is_empty() || waits != self.waits_seen,
            compile_ms,
        });
        self.waits_seen = waits;
        PassClock::Mark(self.marks.len() - 1)
    }

    /// Wait for the frame and read every pass's time (milliseconds, by mark index).
    pub fn finish(&mut self, gpu: &Gpu) -> Result<Vec<f64>, GpuError> {
        let Some((set, resolve)) = &self.queries else {
            return Ok(Vec::new());
        };
        if self.marks.is_empty() {
            return Ok(Vec::new());
        }
        let count = self.marks.len() as u32 * 2;
        let mut enc = gpu.device.create_command_encoder(&wgpu::CommandEncoderDescriptor {
            label: Some("comb.timeline.resolve"),
        });
        enc.resolve_query_set(set, 0..count, resolve, 0);
        gpu.queue.submit([enc.finish()]);
        let bytes = gpu.read_buffer(resolve, count as u64 * 8)?;
        self.waits_seen = gpu.waits.load(Ordering::Relaxed);
        let ticks: Vec<u64> = bytes
            .chunks_exact(8)
            .map(|b| u64::from_le_bytes(b.try_into().expect("8 bytes")))
            .collect();
        let ns_per_tick = gpu.queue.get_timestamp_period() as f64;
        let mut times = Vec::with_capacity(self.marks.len());
        let mut previous_end: Option<u64> = None;
        for m in &self.marks {
            let (begin, end) = (ticks[m.begin as usize], ticks[m.end as usize]);
            let start = match previous_end {
                Some(p) if !m.restart => p,
                _ => begin,
            };
            times.push((end.saturating_sub(start) as f64 * ns_per_tick * 1e-6 - m.compile_ms).max(0.0));
            previous_end = Some(end.max(previous_end.unwrap_or(0)));
        }
        Ok(times)
    }
}

/// A timestamp written by an empty compute pass (needs only the TIMESTAMP_QUERY feature).
fn stamp(enc: &mut wgpu::CommandEncoder, set: &wgpu::QuerySet, index: u32) {
    enc.begin_compute_pass(&wgpu::ComputePassDescriptor {
        label: Some("comb.timeline.stamp"),
        timestamp_writes: Some(wgpu::ComputePassTimestampWrites {
            query_set: set,
            beginning_of_pass_write_index: Some(index),
            end_of_pass_write_index: None,
        }),
    });
}
