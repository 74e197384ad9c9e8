//! Slurm job arrays: a baked groom, frames, chunk size and output patterns in; a job directory (manifest, one sbatch script per submission, per-task logs and exit records) out, submitted with sbatch; and back: each frame finished, failed, queued or missing, and the failed and missing ones resubmitted.
//!
//! A job directory holds `job.json` (the [`Job`] manifest), `groom.guides` (the groom baked once, with its overrides
//! and animation: every task reads it instead of baking), `submit-N.sbatch` (submission N: one array task per chunk of
//! frames, each running `comb render BAKED --frames CHUNK`), `logs/N-TASK.log` (Slurm's output of each task) and
//! `exit/N.TASK` (the exit code each task recorded as it ended; the task exits with it, so Slurm sees it too). A frame's
//! state comes from its files first ([`super::sequence::frame_state`]: the EXR decodes and carries this frame's
//! marker), then from its task: an exit record, or `squeue` still listing it.

use super::frames::Frames;
use super::sequence::{frame_groom, frame_key, frame_state, State};
use crate::export::atomic;
use crate::groom::{self, GroomError};
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};

/// The manifest's name in a job directory.
pub const MANIFEST: &str = "job.json";
/// The baked groom's name in a job directory.
pub const BAKED: &str = "groom.guides";

/// One submission of a job: the frames of each array task.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Submission {
    /// 1 for the first, then one more per resubmission.
    pub index: u32,
    /// Frames of each array task (task i renders `chunks[i]`).
    pub chunks: Vec<Vec<u32>>,
    /// The Slurm job id sbatch answered (None: written with --dry-run, not submitted).
    pub job_id: Option<String>,
}

/// A farm job: what every task runs and every submission so far.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Job {
    /// Job name (Slurm's --job-name).
    pub name: String,
    /// The comb binary the tasks run (absolute).
    pub comb: PathBuf,
    /// Every frame of the job, in order.
    pub frames: Vec<u32>,
    /// Frames per array task.
    pub chunk: u32,
    /// EXR pattern (absolute, with its frame placeholder).
    pub exr: PathBuf,
    /// PNG preview pattern (absolute): the review movie is made from these.
    pub png: PathBuf,
    /// Slurm partition (None: the cluster's default).
    pub partition: Option<String>,
    /// CPUs per task.
    pub cpus_per_task: u32,
    /// Every submission, first to last.
    pub submissions: Vec<Submission>,
}

/// Errors of a farm job directory or scheduler.
#[derive(Debug, thiserror::Error)]
pub enum FarmError {
    /// A job directory that is not one (exit 2).
    #[error("{0}: {1}")]
    BadJob(PathBuf, String),
    /// sbatch or squeue could not run or refused (exit 1).
    #[error("{0}")]
    Scheduler(String),
}

impl Job {
    /// The job's frames split into tasks of `chunk` frames.
    pub fn chunks(frames: &[u32], chunk: u32) -> Vec<Vec<u32>> {
        frames.chunks(chunk.max(1) as usize).map(<[u32]>::to_vec).collect()
    }

    /// Read `DIR/job.json`.
    pub fn read(dir: &Path) -> Result<Job, FarmError> {
        let path = dir.join(MANIFEST);
        let text = std::fs::read_to_string(&path)
            .map_err(|e| FarmError::BadJob(path.clone(), format!("not a comb farm job directory ({e})")))?;
        serde_json::from_str(&text).map_err(|e| FarmError::BadJob(path, format!("not a comb farm manifest: {e}")))
    }

    /// Write `DIR/job.json` atomically.
    pub fn write(&self, dir: &Path) -> std::io::Result<()> {
        let text = serde_json::to_string_pretty(self).map_err(std::io::Error::other)? + "\n";
        atomic::write_atomic(&dir.join(MANIFEST), text.as_bytes())
    }

    /// The sbatch script of submission `s` in job directory `dir` (absolute).
    pub fn script(&self, dir: &Path, s: &Submission) -> String {
        let q = shell_quote;
        let chunks: Vec<String> = s.chunks.iter().map(|c| q(&Frames::to_arg(c))).collect();
        let baked = dir.join(BAKED);
        let logs = dir.join("logs");
        let exits = dir.join("exit");
        let mut out = String::from("#!/bin/bash\n");
        // #SBATCH lines are not shell: the job directory and name are checked to need no quoting ([`plain_path`]).
        out += &format!("#SBATCH --job-name={}\n", self.name);
        out += &format!("#SBATCH --array=0-{}\n", s.chunks.len().saturating_sub(1));
        out += &format!("#SBATCH --output={}/{}-%a.log\n", logs.display(), s.index);
        out += &format!("#SBATCH --cpus-per-task={}\n", self.cpus_per_task);
        if let Some(p) = &self.partition {
            out += &format!("#SBATCH --partition={p}\n");
        }
        out += &format!(
            "# comb farm: submission {} of {} ({} tasks, {} frames). Each array task renders its chunk of frames from the\n\
             # groom baked once (skipping frames already complete), records its exit code and exits with it.\n",
            s.index,
            dir.display(),
            s.chunks.len(),
            s.chunks.iter().map(Vec::len).sum::<usize>()
        );
        out += &format!("FRAMES=({})\n", chunks.join(" "));
        out += "TASK=\"${SLURM_ARRAY_TASK_ID:?run this script with sbatch (it is a job array)}\"\n";
        out += &format!("EXIT={}/{}.\"$TASK\"\n", q(&exits.display().to_string()), s.index);
        out += "rm -f \"$EXIT\"\n";
        out += "# Mesa's software rasterizer (lavapipe) otherwise starts a thread per core of the node, not of the task.\n";
        out += "export LP_NUM_THREADS=\"${LP_NUM_THREADS:-${SLURM_CPUS_PER_TASK:-1}}\"\n";
        out += "echo \"comb farm: task $TASK on $(hostname): frames ${FRAMES[$TASK]}, start $(date +%s.%N)\"\n";
        out += &format!(
            "{} render {} --frames \"${{FRAMES[$TASK]}}\" -o {} --png {}\n",
            q(&self.comb.display().to_string()),
            q(&baked.display().to_string()),
            q(&self.exr.display().to_string()),
            q(&self.png.display().to_string())
        );
        out += "rc=$?\n";
        out += "echo \"$rc\" > \"$EXIT.tmp\" && mv \"$EXIT.tmp\" \"$EXIT\"\n";
        out += "echo \"comb farm: task $TASK exit $rc, end $(date +%s.%N)\"\n";
        out += "exit \"$rc\"\n";
        out
    }

    /// The path of submission `index`'s script.
    pub fn script_path(dir: &Path, index: u32) -> PathBuf {
        dir.join(format!("submit-{index}.sbatch"))
    }

    /// The log of task `task` of submission `index`.
    pub fn log_path(dir: &Path, index: u32, task: usize) -> PathBuf {
        dir.join("logs").join(format!("{index}-{task}.log"))
    }
}

/// True when `s` can stand in an `#SBATCH` line as it is (no whitespace, quotes, `#` or `$`).
pub fn plain_path(s: &str) -> bool {
    !s.is_empty() && s.chars().all(|c| c.is_ascii_alphanumeric() || "-_./,=:@+".contains(c))
}

/// Quote for bash: single quotes, with embedded single quotes closed and escaped.
pub fn shell_quote(s: &str) -> String {
    if !s.is_empty() && s.chars().all(|c| c.is_ascii_alphanumeric() || "-_./,=:@%+".contains(c)) {
        return s.to_string();
    }
    format!("'{}'", s.replace('\'', "'\\''"))
}

/// Slurm's default `MaxArraySize`: array indices 0 ..= 1000.
pub const DEFAULT_MAX_ARRAY_SIZE: u32 = 1001;

/// How many tasks one job array may hold on this cluster: its `MaxArraySize` (array indices are 0 ..
/// MaxArraySize - 1), and where that number came from.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct ArrayLimit {
    /// Most tasks in one array.
    pub tasks: u32,
    /// `scontrol show config`, or why Slurm's default was taken.
    pub source: String,
}

/// This cluster's [`ArrayLimit`]: `scontrol show config` where a controller answers within 5 s, else Slurm's default.
pub fn array_limit() -> ArrayLimit {
    let default = |why: String| ArrayLimit {
        tasks: DEFAULT_MAX_ARRAY_SIZE,
        source: format!("Slurm's default ({why})"),
    };
    let child = std::process::Command::new("scontrol")
        .args(["show", "config"])
        .stdin(std::process::Stdio::null())
        .stdout(std::process::Stdio::piped())
        .stderr(std::process::Stdio::null())
        .spawn();
    let mut child = match child {
        Ok(c) => c,
        Err(e) => return default(format!("no scontrol: {e}")),
    };
    let start = std::time::Instant::now();
    let status = loop {
        match child.try_wait() {
            Ok(Some(status)) => break status,
            Ok(None) if start.elapsed() < std::time::Duration::from_secs(5) => {
                std::thread::sleep(std::time::Duration::from_millis(20))
            }
            _ => {
                let _ = child.kill();
                let _ = child.wait();
                return default("scontrol did not answer within 5 s".into());
            }
        }
    };
    let mut text = String::new();
    if let Some(mut out) = child.stdout.take() {
        let _ = std::io::Read::read_to_string(&mut out, &mut text);
    }
    if !status.success() {
        return default(format!("scontrol show config failed: {status}"));
    }
    parse_max_array_size(&text)
        .map(|tasks| ArrayLimit {
            tasks,
            source: "MaxArraySize of this cluster (scontrol show config)".into(),
        })
        .unwrap_or_else(|| default("scontrol show config printed no MaxArraySize".into()))
}

/// `MaxArraySize = N` from `scontrol show config`'s text (N >= 1).
pub fn parse_max_array_size(text: &str) -> Option<u32> {
    text.lines().find_map(|line| {
        let (key, value) = line.split_once('=')?;
        (key.trim() == "MaxArraySize")
            .then(|| value.trim().parse::<u32>().ok())
            .flatten()
            .filter(|&n| n >= 1)
    })
}

/// Refuse more array tasks than one array may hold, with the numbers and the chunk size that would fit.
pub fn check_array(frames: usize, chunk: u32, limit: &ArrayLimit) -> Result<(), String> {
    let tasks = frames.div_ceil(chunk.max(1) as usize);
    if tasks <= limit.tasks as usize {
        return Ok(());
    }
    let fits = frames.div_ceil(limit.tasks as usize);
    Err(format!(
        "{frames} frames at --chunk {chunk} make {tasks} array tasks, and one Slurm job array holds at most {} here          ({}): use --chunk {fits} or more, or split the range",
        limit.tasks, limit.source
    ))
}

/// Write submission `s`'s script (and the logs and exit directories) and, unless `dry_run`, submit it with sbatch;
/// the manifest is written with the submission added (and its job id). More chunks than `limit` holds are refused.
pub fn submit(
    job: &mut Job,
    dir: &Path,
    chunks: Vec<Vec<u32>>,
    dry_run: bool,
    limit: &ArrayLimit,
) -> Result<Submission, anyhow::Error> {
    if chunks.len() > limit.tasks as usize {
        return Err(FarmError::Scheduler(format!(
            "{} array tasks, and one Slurm job array holds at most {} here ({}): resubmit with a larger chunk",
            chunks.len(),
            limit.tasks,
            limit.source
        ))
        .into());
    }
    let index = job.submissions.iter().map(|s| s.index).max().unwrap_or(0) + 1;
    let mut s = Submission {
        index,
        chunks,
        job_id: None,
    };
    std::fs::create_dir_all(dir.join("logs"))?;
    std::fs::create_dir_all(dir.join("exit"))?;
    let script = Job::script_path(dir, index);
    atomic::write_atomic(&script, job.script(dir, &s).as_bytes())?;
    if !dry_run {
        let out = std::process::Command::new("sbatch")
            .arg("--parsable")
            .arg(&script)
            .output()
            .map_err(|e| {
                FarmError::Scheduler(format!(
                    "cannot run sbatch ({e}); is Slurm installed? --dry-run writes the script without submitting it"
                ))
            })?;
        if !out.status.success() {
            return Err(FarmError::Scheduler(format!(
                "sbatch {} failed ({}): {}",
                script.display(),
                out.status,
                String::from_utf8_lossy(&out.stderr).trim()
            ))
            .into());
        }
        let id = String::from_utf8_lossy(&out.stdout)
            .trim()
            .split(';')
            .next()
            .unwrap_or("")
            .to_string();
        if id.is_empty() {
            return Err(FarmError::Scheduler(format!("sbatch {} answered no job id", script.display())).into());
        }
        s.job_id = Some(id);
    }
    job.submissions.push(s.clone());
    job.write(dir)?;
    Ok(s)
}

/// What became of each frame of a job.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Status {
    /// Complete on disk.
    pub finished: Vec<u32>,
    /// Not complete, and its task ended with an error or vanished from the queue without an exit record: (frame, why).
    pub failed: Vec<(u32, String)>,
    /// Not complete, its task still queued or running.
    pub queued: Vec<u32>,
    /// Not complete and nothing will make it: never submitted, or its task ended well and the frame went missing since.
    pub missing: Vec<(u32, String)>,
}

impl Status {
    /// Frames to resubmit: failed and missing, in job order.
    pub fn to_resubmit(&self, job: &Job) -> Vec<u32> {
        job.frames
            .iter()
            .copied()
            .filter(|f| self.failed.iter().chain(&self.missing).any(|(g, _)| g == f))
            .collect()
    }

    /// The report `comb farm status` prints.
    pub fn report(&self, dir: &Path, job: &Job) -> String {
        let list = |v: &[u32]| {
            if v.is_empty() {
                String::new()
            } else {
                format!(": {}", Frames::to_arg(v))
            }
        };
        let firsts = |v: &[(u32, String)]| v.iter().map(|(f, _)| *f).collect::<Vec<_>>();
        let mut out = format!(
            "job {} ({} frames, {} submission(s))\n",
            dir.display(),
            job.frames.len(),
            job.submissions.len()
        );
        out += &format!("finished {}{}\n", self.finished.len(), list(&self.finished));
        out += &format!("failed {}{}\n", self.failed.len(), list(&firsts(&self.failed)));
        out += &format!("queued {}{}\n", self.queued.len(), list(&self.queued));
        out += &format!("missing {}{}\n", self.missing.len(), list(&firsts(&self.missing)));
        let mut reasons: Vec<&String> = self.failed.iter().chain(&self.missing).map(|(_, why)| why).collect();
        reasons.dedup();
        for why in reasons {
            out += &format!("  {why}\n");
        }
        out
    }
}

/// Array task ids of `job_id` that squeue still lists (pending or running); None when squeue cannot say.
fn queued_tasks(job_id: &str) -> Option<Vec<usize>> {
    let out = std::process::Command::new("squeue")
        .args(["-h", "-r", "-j", job_id, "-o", "%K"])
        .output()
        .ok()?;
    if !out.status.success() {
        // A job id squeue no longer knows is a finished job, not an error.
        let err = String::from_utf8_lossy(&out.stderr);
        return err.contains("Invalid job id").then(Vec::new);
    }
    Some(
        String::from_utf8_lossy(&out.stdout)
            .lines()
            .filter_map(|l| l.trim().parse().ok())
            .collect(),
    )
}

/// The state of every frame of the job in `dir`.
pub fn status(dir: &Path) -> anyhow::Result<Status> {
    status_after(dir, &[])
}

/// [`status`], taking the frames in `verified` as finished without reading them again (a poll that verified them).
fn status_after(dir: &Path, verified: &[u32]) -> anyhow::Result<Status> {
    let job = Job::read(dir)?;
    let baked = dir.join(BAKED);
    let input = groom::open(Some(&baked), &[])?;
    let loaded = input.groom();
    let mut queued_of: std::collections::HashMap<u32, Option<Vec<usize>>> = std::collections::HashMap::new();
    let mut st = Status::default();
    let (exr, png) = (
        super::frames::Pattern::parse(&job.exr).map_err(|m| FarmError::BadJob(dir.join(MANIFEST), m))?,
        super::frames::Pattern::parse(&job.png).map_err(|m| FarmError::BadJob(dir.join(MANIFEST), m))?,
    );
    for &f in &job.frames {
        if verified.contains(&f) {
            st.finished.push(f);
            continue;
        }
        let key = frame_key(
            &frame_groom(loaded, f).map_err(|e: GroomError| anyhow::Error::from(e))?,
            f,
        );
        let state = frame_state(&exr.path(f), Some(&png.path(f)), &key);
        if state == State::Complete {
            st.finished.push(f);
            continue;
        }
        let Some((s, task)) = job
            .submissions
            .iter()
            .rev()
            .find_map(|s| s.chunks.iter().position(|c| c.contains(&f)).map(|t| (s, t)))
        else {
            st.missing.push((f, "never submitted".into()));
            continue;
        };
        let log = Job::log_path(dir, s.index, task);
        let exit = std::fs::read_to_string(dir.join("exit").join(format!("{}.{task}", s.index)))
            .ok()
            .and_then(|t| t.trim().parse::<i32>().ok());
        match (exit, &s.job_id) {
            (Some(0), _) => st.missing.push((
                f,
                format!(
                    "submission {} task {task} ended well, but frame {f} is not complete: {}",
                    s.index,
                    describe(&state)
                ),
            )),
            (Some(rc), _) => st.failed.push((
                f,
                format!("submission {} task {task} exited {rc} (log {})", s.index, log.display()),
            )),
            (None, None) => st.missing.push((
                f,
                format!("submission {} was written with --dry-run, not submitted", s.index),
            )),
            (None, Some(id)) => {
                let queued = queued_of.entry(s.index).or_insert_with(|| queued_tasks(id));
                match queued {
                    Some(tasks) if !tasks.contains(&task) => st.failed.push((f, format!("submission {} task {task} (job {id}) left the queue without an exit record: killed, cancelled or lost (log {})", s.index, log.display()))),
                    _ => st.queued.push(f),
                }
            }
        }
    }
    Ok(st)
}

fn describe(state: &State) -> String {
    match state {
        State::Missing => "its EXR is missing".into(),
        State::Incomplete(why) => why.clone(),
        State::Complete => "complete".into(),
    }
}

/// Poll [`status`] until no frame is queued or `timeout` passes; the last status. A frame found finished is not read
/// again by the next polls (its files are written whole, by rename), so a poll costs the frames still to come.
pub fn wait(dir: &Path, timeout: std::time::Duration) -> anyhow::Result<Status> {
    let start = std::time::Instant::now();
    let mut verified = Vec::new();
    loop {
        let st = status_after(dir, &verified)?;
        if st.queued.is_empty() || start.elapsed() >= timeout {
            return Ok(st);
        }
        verified = st.finished.clone();
        std::thread::sleep(std::time::Duration::from_millis(250));
    }
}
