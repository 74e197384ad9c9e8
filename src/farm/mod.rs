//! Frame ranges and render farms: a groom, a frame range and output patterns in; frames rendered in one process (resumable), Slurm job arrays written and submitted, their finished, failed and missing frames reported and resubmitted, and review movies out.
//!
//! `frames` parses ranges and patterns, `sequence` renders a range in one process, `slurm` writes, submits and
//! collects job arrays, `movie` turns finished frames into an H.264 movie and a contact sheet through ffmpeg.

pub mod frames;
pub mod movie;
pub mod sequence;
pub mod slurm;
