//! The live viewer (`comb view`, cargo feature `view`): a groom file, `--set` overrides and window options in; a window with the rendered hair, the seed's control panel generated from the schema, hot reload, save-back and scripted screenshots out.
//!
//! Data flow: `live::Live` holds the groom on screen (last good file + unsaved edits) and
//! decides which stages rerun; `app::App` owns the window, the shared wgpu device
//! (`surface`), the renderer and egui, and a thread running `reload::Watcher`;
//! `panel` turns the schema table into widgets and returns edits; `orbit` maps the mouse
//! to the camera section; `image` turns the beauty layer into the viewport texture; `sim` runs the guide dynamics live
//! (play, pause, step, reset, the head turned by keys or Shift+drag) when the groom has `dynamics.enabled`.

pub mod app;
pub mod image;
pub mod live;
pub mod orbit;
pub mod panel;
pub mod sim;
pub mod surface;

use std::path::PathBuf;

/// The panel font (DejaVu Sans, Bitstream Vera licence: assets/fonts/DejaVuSans-LICENSE.txt).
pub const FONT: &[u8] = include_bytes!("../../assets/fonts/DejaVuSans.ttf");

/// What `comb view` was asked to do.
#[derive(Clone, Debug)]
pub struct Options {
    /// The groom (or baked file); the embedded default when `None`.
    pub path: Option<PathBuf>,
    /// `--set PATH=VALUE` overrides (they start as unsaved edits).
    pub overrides: Vec<String>,
    /// Save what the window shows after the last frame.
    pub screenshot: Option<PathBuf>,
    /// Exit after this many window frames.
    pub frames: Option<u64>,
    /// Viewport width in pixels (the window adds the panel).
    pub width: u32,
    /// Viewport height in pixels.
    pub height: u32,
    /// Adapter name filter.
    pub adapter: Option<String>,
    /// Render the hair every frame; otherwise only after a change (a reload then never waits for a frame in flight).
    pub continuous: bool,
    /// After a change, show a preview first when the groom's own frame is slow, then the groom's own settings when idle.
    pub progressive: bool,
}

/// What a run measured (printed by the command line when it ends).
#[derive(Clone, Debug, Default)]
pub struct Summary {
    /// Window frames presented.
    pub frames: u64,
    /// CPU time of every window frame that rendered hair, ms.
    pub hair_frame_ms: Vec<f64>,
    /// Save-to-frame latency of every reload shown, ms.
    pub reload_ms: Vec<f64>,
    /// The viewport the hair was rendered at.
    pub viewport: (u32, u32),
    /// Strands on screen at the end.
    pub strands: u64,
    /// The adapter.
    pub adapter: String,
}

/// The median of some samples (0 for none).
pub fn median(samples: &[f64]) -> f64 {
    let mut s = samples.to_vec();
    s.sort_by(f64::total_cmp);
    match s.len() {
        0 => 0.0,
        n if n % 2 == 1 => s[n / 2],
        n => 0.5 * (s[n / 2 - 1] + s[n / 2]),
    }
}

impl Summary {
    /// One line per measurement, for stderr.
    pub fn report(&self) -> String {
        let mut out = format!(
            "frames: {} at {}x{}, {} strands, {}\n",
            self.frames, self.viewport.0, self.viewport.1, self.strands, self.adapter
        );
        // The first hair frame pays for the upload and interpolation: leave it out when there are others.
        let steady = if self.hair_frame_ms.len() > 1 {
            &self.hair_frame_ms[1..]
        } else {
            &self.hair_frame_ms[..]
        };
        if !steady.is_empty() {
            let ms = median(steady);
            out += &format!(
                "hair frame: median {ms:.1} ms ({:.2} fps) over {} frames\n",
                1e3 / ms.max(1e-9),
                steady.len()
            );
        }
        if !self.reload_ms.is_empty() {
            out += &format!(
                "reload latency (save to frame): median {:.0} ms over {} reloads\n",
                median(&self.reload_ms),
                self.reload_ms.len()
            );
        }
        out
    }
}

/// Open the window and run until it is closed (or `frames` have been shown).
pub fn run(opts: Options) -> anyhow::Result<Summary> {
    let live = live::Live::open(opts.path.as_deref(), &opts.overrides)?;
    let event_loop = winit::event_loop::EventLoop::<app::UserEvent>::with_user_event().build().map_err(|e| {
        anyhow::anyhow!("cannot open a window: {e} (no display? run under a desktop session, or headless with `xvfb-run -a comb view ...`)")
    })?;
    let mut app = app::App::new(opts, live, event_loop.create_proxy());
    event_loop
        .run_app(&mut app)
        .map_err(|e| anyhow::anyhow!("the window's event loop failed: {e}"))?;
    if let Some(e) = app.error.take() {
        return Err(e);
    }
    Ok(Summary {
        frames: app.frames,
        hair_frame_ms: app.hair_frame_ms.clone(),
        reload_ms: app.reload_ms.clone(),
        viewport: app.viewport,
        strands: app.live_counts().1,
        adapter: app.adapter.clone(),
    })
}
