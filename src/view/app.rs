//! The window loop: winit events, file-change events from the watcher thread and the `Live` state in; each frame advances a live simulation, runs the pending stages, renders the hair, draws the panel with egui into the swapchain, and (with `--screenshot`) saves what the window shows.

use super::live::{Live, Quality, Reloaded, SimAction, Stage};
use super::panel::{self, Action, Settings, Stats};
use super::surface::{self, Surface};
use super::{image, orbit, Options};
use crate::render::Renderer;
use std::collections::VecDeque;
use std::path::PathBuf;
use std::sync::Arc;
use std::time::{Duration, Instant, SystemTime};
use winit::application::ApplicationHandler;
use winit::event::WindowEvent;
use winit::event_loop::{ActiveEventLoop, EventLoopProxy};
use winit::window::{Window, WindowId};

/// Panel width in points.
pub const PANEL_WIDTH: f32 = 340.0;

/// Events from outside the window.
#[derive(Debug)]
pub enum UserEvent {
    /// A watched file changed and then stayed quiet for the debounce window.
    FilesChanged,
    /// The watcher could not be set up.
    WatchError(String),
}

/// The hair image as a texture egui draws.
struct ViewportImage {
    texture: wgpu::Texture,
    id: egui::TextureId,
}

/// Everything that exists once the window does.
struct Running {
    window: Arc<Window>,
    surface: Surface,
    renderer: Renderer,
    ctx: egui::Context,
    egui_state: egui_winit::State,
    painter: egui_wgpu::Renderer,
    image: Option<ViewportImage>,
    settings: Settings,
    stats: Stats,
    viewport_px: (u32, u32),
    needs_frame: bool,
    needs_redraw: bool,
    presents: VecDeque<Instant>,
    /// The save whose first frame is being drawn (reported once presented).
    latency_pending: Option<SystemTime>,
    /// The preview is on screen: the groom's own frame follows when no change is waiting.
    groom_due: bool,
    /// The save a preview showed first, until the groom's own frame of it is presented.
    latency_groom: Option<SystemTime>,
    /// The last frame at the groom's own settings took longer than [`PREVIEW_ABOVE_MS`] (or none was drawn yet).
    slow_groom: bool,
}

/// A change shows a preview first when the groom's own frame took longer than this (ms of the hair frame).
pub const PREVIEW_ABOVE_MS: f64 = 150.0;

/// The application: the viewer state, and the window once it is open.
pub struct App {
    opts: Options,
    live: Live,
    proxy: EventLoopProxy<UserEvent>,
    watch: Option<std::sync::mpsc::Sender<Vec<PathBuf>>>,
    watched: Vec<PathBuf>,
    running: Option<Running>,
    /// The first fatal error (the loop exits with it).
    pub error: Option<anyhow::Error>,
    /// Window frames presented.
    pub frames: u64,
    /// CPU time of every window frame that rendered hair, ms.
    pub hair_frame_ms: Vec<f64>,
    /// Save-to-frame latency of every reload shown, ms.
    pub reload_ms: Vec<f64>,
    /// The viewport size the hair was last rendered at.
    pub viewport: (u32, u32),
    /// The adapter.
    pub adapter: String,
    /// `COMB_VIEW_TRACE`: a file that gets one line per hair frame drawn with a live simulation (the tests' hook).
    trace: Option<PathBuf>,
}

/// The environment variable naming the simulation trace file ([`trace_line`]).
pub const TRACE_ENV: &str = "COMB_VIEW_TRACE";

/// One line of the simulation trace: the frame, playing or paused, the head's turn, the camera's yaw, the digest of the
/// guides read back, how far they are from the rest pose carried by the head, and the digest of the picture uploaded
/// to the viewport.
pub fn trace_line(sim: &super::sim::LiveSim, camera_yaw: f32, rgba: &[u8]) -> String {
    format!(
        "frame={} playing={} turn_yaw={:.1} turn_pitch={:.1} camera_yaw={camera_yaw:.3} state={:016x} offset={:.6e} image={:016x}\n",
        sim.frame,
        u8::from(sim.playing),
        sim.turn_deg[0],
        sim.turn_deg[1],
        sim.digest(),
        sim.offset_from_rest(),
        super::sim::fnv(rgba.iter().copied())
    )
}

/// Watch `files` on a thread; every debounced change becomes a `FilesChanged` event. Send a new list to watch other files.
fn spawn_watcher(files: Vec<PathBuf>, proxy: EventLoopProxy<UserEvent>) -> std::sync::mpsc::Sender<Vec<PathBuf>> {
    let (tx, rx) = std::sync::mpsc::channel::<Vec<PathBuf>>();
    std::thread::spawn(move || {
        let mut watcher = match crate::reload::Watcher::new(&files, crate::reload::DEBOUNCE) {
            Ok(w) => {
                eprintln!(
                    "watching {}",
                    files
                        .iter()
                        .map(|p| p.display().to_string())
                        .collect::<Vec<_>>()
                        .join(", ")
                );
                w
            }
            Err(e) => {
                let _ = proxy.send_event(UserEvent::WatchError(e));
                return;
            }
        };
        loop {
            match rx.try_recv() {
                Ok(files) => match crate::reload::Watcher::new(&files, crate::reload::DEBOUNCE) {
                    Ok(w) => watcher = w,
                    Err(e) => {
                        let _ = proxy.send_event(UserEvent::WatchError(e));
                    }
                },
                Err(std::sync::mpsc::TryRecvError::Disconnected) => return,
                Err(std::sync::mpsc::TryRecvError::Empty) => {}
            }
            if watcher.wait(Duration::from_millis(50)) && proxy.send_event(UserEvent::FilesChanged).is_err() {
                return;
            }
        }
    });
    tx
}

fn fonts() -> egui::FontDefinitions {
    let mut fonts = egui::FontDefinitions::empty();
    fonts
        .font_data
        .insert("DejaVuSans".into(), Arc::new(egui::FontData::from_static(super::FONT)));
    for family in [egui::FontFamily::Proportional, egui::FontFamily::Monospace] {
        fonts.families.insert(family, vec!["DejaVuSans".into()]);
    }
    fonts
}

impl App {
    /// The viewer state and the event loop's proxy (for the watcher thread).
    pub fn new(opts: Options, live: Live, proxy: EventLoopProxy<UserEvent>) -> App {
        App {
            opts,
            live,
            proxy,
            watch: None,
            watched: Vec::new(),
            running: None,
            error: None,
            frames: 0,
            hair_frame_ms: Vec::new(),
            reload_ms: Vec::new(),
            viewport: (0, 0),
            adapter: String::new(),
            trace: std::env::var_os(TRACE_ENV).map(PathBuf::from),
        }
    }

    fn fail(&mut self, event_loop: &ActiveEventLoop, e: anyhow::Error) {
        if self.error.is_none() {
            self.error = Some(e);
        }
        event_loop.exit();
    }

    fn open_window(&mut self, event_loop: &ActiveEventLoop) -> anyhow::Result<Running> {
        let name = self
            .live
            .path()
            .map(|p| p.display().to_string())
            .unwrap_or_else(|| "embedded default groom".into());
        let attrs = Window::default_attributes()
            .with_title(format!("comb view: {name}"))
            .with_inner_size(winit::dpi::PhysicalSize::new(
                self.opts.width + PANEL_WIDTH as u32,
                self.opts.height,
            ));
        let window = Arc::new(
            event_loop
                .create_window(attrs)
                .map_err(|e| anyhow::anyhow!("cannot open a window: {e}"))?,
        );
        let (gpu, surface) = surface::open(
            window.clone(),
            event_loop.owned_display_handle(),
            self.opts.adapter.as_deref(),
        )?;
        self.adapter = gpu.describe();
        eprintln!("adapter: {}", self.adapter);
        let max_texture = gpu.limits.max_texture_dimension_2d as usize;
        let painter = egui_wgpu::Renderer::new(
            &gpu.device,
            surface.config.format,
            egui_wgpu::RendererOptions::default(),
        );
        let renderer = Renderer::new(gpu)?;
        let ctx = egui::Context::default();
        ctx.set_fonts(fonts());
        ctx.set_visuals(egui::Visuals::dark());
        let egui_state = egui_winit::State::new(
            ctx.clone(),
            egui::ViewportId::ROOT,
            &window,
            Some(window.scale_factor() as f32),
            None,
            Some(max_texture),
        );
        let stats = Stats {
            adapter: self.adapter.clone(),
            ..Default::default()
        };
        Ok(Running {
            window,
            surface,
            renderer,
            ctx,
            egui_state,
            painter,
            image: None,
            settings: Settings {
                continuous: self.opts.continuous,
                progressive: self.opts.progressive,
            },
            stats,
            viewport_px: (self.opts.width.max(1), self.opts.height.max(1)),
            needs_frame: true,
            needs_redraw: true,
            presents: VecDeque::new(),
            latency_pending: None,
            groom_due: false,
            latency_groom: None,
            slow_groom: true,
        })
    }

    fn restart_watch(&mut self) {
        let files = self.live.watched();
        if files.is_empty() || files == self.watched {
            return;
        }
        self.watched = files.clone();
        match &self.watch {
            Some(tx) => {
                let _ = tx.send(files);
            }
            None => self.watch = Some(spawn_watcher(files, self.proxy.clone())),
        }
    }

    /// Upload the hair image, (re)creating the texture at a new size.
    fn upload(r: &mut Running, width: u32, height: u32, rgba: &[u8]) {
        let device = &r.renderer.gpu.device;
        let fits = r
            .image
            .as_ref()
            .is_some_and(|i| i.texture.width() == width && i.texture.height() == height);
        if !fits {
            let texture = device.create_texture(&wgpu::TextureDescriptor {
                label: Some("comb.view.viewport"),
                size: wgpu::Extent3d {
                    width,
                    height,
                    depth_or_array_layers: 1,
                },
                mip_level_count: 1,
                sample_count: 1,
                dimension: wgpu::TextureDimension::D2,
                // egui samples user textures as gamma-space Rgba8Unorm.
                format: wgpu::TextureFormat::Rgba8Unorm,
                usage: wgpu::TextureUsages::TEXTURE_BINDING | wgpu::TextureUsages::COPY_DST,
                view_formats: &[],
            });
            let view = texture.create_view(&Default::default());
            let id = match &r.image {
                Some(old) => {
                    r.painter
                        .update_egui_texture_from_wgpu_texture(device, &view, wgpu::FilterMode::Linear, old.id);
                    old.id
                }
                None => r
                    .painter
                    .register_native_texture(device, &view, wgpu::FilterMode::Linear),
            };
            r.image = Some(ViewportImage { texture, id });
        }
        if let Some(image) = &r.image {
            r.renderer.gpu.queue.write_texture(
                image.texture.as_image_copy(),
                rgba,
                wgpu::TexelCopyBufferLayout {
                    offset: 0,
                    bytes_per_row: Some(4 * width),
                    rows_per_image: Some(height),
                },
                wgpu::Extent3d {
                    width,
                    height,
                    depth_or_array_layers: 1,
                },
            );
        }
    }

    /// One window frame.
    fn redraw(&mut self, event_loop: &ActiveEventLoop) -> anyhow::Result<()> {
        let t0 = Instant::now();
        let Some(r) = self.running.as_mut() else { return Ok(()) };
        r.needs_redraw = false;
        let live = &mut self.live;

        // 0. The live simulation (dynamics.enabled): started or restarted to match the groom, advanced with the clock.
        if live.sync_sim(&r.renderer.gpu) | live.advance_sim(&r.renderer.gpu, Instant::now()) {
            r.needs_frame = true;
        }

        // 1. The hair: pending stages, then the frame, into the viewport texture. A change shows the preview first when the
        // groom's own frame is slow (progressive), and the groom's own frame once no further change is waiting.
        let changed = r.needs_frame || r.image.is_none();
        let hair = r.settings.continuous || changed || live.pending != Stage::None || r.groom_due;
        let progressive = r.settings.progressive && !r.settings.continuous && r.slow_groom && live.preview_differs();
        let quality = if changed && progressive {
            Quality::Preview
        } else {
            Quality::Groom
        };
        if hair {
            r.needs_frame = false;
            let (w, h) = quality.size(r.viewport_px.0, r.viewport_px.1);
            let t = Instant::now();
            match live.render(&r.renderer, w, h, quality) {
                Ok(frame) => {
                    if let Some(beauty) = frame.layer(&crate::render::Layer::Beauty) {
                        let rgba = image::beauty_to_srgb8(beauty, image::BACKGROUND);
                        Self::upload(r, frame.width, frame.height, &rgba);
                        if let (Some(path), Some(sim)) = (&self.trace, &live.sim) {
                            use std::io::Write;
                            let line = trace_line(sim, live.groom.camera.yaw, &rgba);
                            let written = std::fs::OpenOptions::new()
                                .create(true)
                                .append(true)
                                .open(path)
                                .and_then(|mut f| f.write_all(line.as_bytes()));
                            if let Err(e) = written {
                                eprintln!("warning: cannot write {TRACE_ENV} {}: {e}", path.display());
                            }
                        }
                    }
                    r.stats.passes = frame.passes.iter().map(|p| (p.name(), p.ms)).collect();
                    if let Some(plan) = &frame.plan {
                        let lod = &plan.lod;
                        r.stats.lod = (
                            lod.drawn() as u64,
                            lod.strands as u64 * lod.instances.len() as u64,
                            lod.instances
                                .iter()
                                .map(|i| i.why.clone())
                                .chain([format!("occlusion: {}", plan.occlusion_why())])
                                .chain(frame.occluded.as_ref().map(|hidden| {
                                    format!(
                                        "{} drawn strands wholly behind the scalp, skipped by the camera's hair passes",
                                        hidden.iter().sum::<u64>()
                                    )
                                }))
                                .collect(),
                        );
                    }
                    r.stats.quality = quality;
                    if let Some(saved) = live.saved_at.take() {
                        r.latency_pending = Some(saved);
                        r.latency_groom = (quality == Quality::Preview).then_some(saved);
                    }
                    if quality == Quality::Groom {
                        r.slow_groom = t.elapsed().as_secs_f64() * 1e3 > PREVIEW_ABOVE_MS;
                    }
                    self.viewport = (frame.width, frame.height);
                }
                Err(e) => live.edit_error = Some(e.to_string()),
            }
            r.groom_due = quality == Quality::Preview;
        }

        // 2. The panel and the viewport's mouse input.
        let raw = r.egui_state.take_egui_input(&r.window);
        let mut actions = Vec::new();
        let mut camera = None;
        let mut viewport_rect = None;
        let image_id = r.image.as_ref().map(|i| i.id);
        let (stats, settings) = (&r.stats, &mut r.settings);
        let live_ref: &Live = live;
        let mut output = r.ctx.run_ui(raw, |ui| {
            egui::Panel::right("comb.view.panel")
                .exact_size(PANEL_WIDTH)
                .resizable(false)
                .show(ui, |ui| {
                    actions = panel::show(ui, live_ref, stats, settings);
                });
            egui::CentralPanel::default()
                .frame(egui::Frame::NONE.fill(egui::Color32::from_rgb(25, 28, 36)))
                .show(ui, |ui| {
                    let rect = ui.max_rect();
                    viewport_rect = Some(rect);
                    let response = ui.allocate_rect(rect, egui::Sense::click_and_drag());
                    if let Some(id) = image_id {
                        ui.painter().image(
                            id,
                            rect,
                            egui::Rect::from_min_max(egui::pos2(0.0, 0.0), egui::pos2(1.0, 1.0)),
                            egui::Color32::WHITE,
                        );
                    }
                    let mut cam = live_ref.groom.camera.clone();
                    let before = cam.clone();
                    // The pointer's motion while dragging, the frame that releases the button included: on a slow
                    // frame the last moves arrive with the release, and egui's drag_delta drops them.
                    let by = |b: egui::PointerButton| response.dragged_by(b) || response.drag_stopped_by(b);
                    let delta = if response.dragged() || response.drag_stopped() {
                        ui.input(|i| i.pointer.delta())
                    } else {
                        egui::Vec2::ZERO
                    };
                    // Shift+left-drag turns the simulated head; a plain left-drag orbits the camera.
                    let shift = ui.input(|i| i.modifiers.shift);
                    if by(egui::PointerButton::Primary) && shift && live_ref.sim.is_some() {
                        if delta != egui::Vec2::ZERO {
                            let k = super::sim::TURN_DEG_PER_POINT;
                            actions.push(Action::Sim(SimAction::Turn(delta.x * k, delta.y * k)));
                        }
                    } else if by(egui::PointerButton::Primary) {
                        cam = orbit::orbit(&cam, delta.x, delta.y);
                    }
                    if by(egui::PointerButton::Secondary) || by(egui::PointerButton::Middle) {
                        cam = orbit::pan(&cam, delta.x, delta.y, rect.height());
                    }
                    if response.hovered() {
                        let scroll: f32 = ui.input(|i| {
                            i.events
                                .iter()
                                .map(|e| match e {
                                    egui::Event::MouseWheel { unit, delta, .. } => match unit {
                                        egui::MouseWheelUnit::Point => delta.y,
                                        egui::MouseWheelUnit::Line => delta.y * 50.0,
                                        egui::MouseWheelUnit::Page => delta.y * rect.height(),
                                    },
                                    _ => 0.0,
                                })
                                .sum()
                        });
                        if scroll != 0.0 {
                            cam = orbit::zoom(&cam, scroll);
                        }
                    }
                    if cam != before {
                        camera = Some(cam);
                    }
                });
            // Keys with the modifiers held when they were pressed (a whole Ctrl+S can arrive within one slow frame).
            let typing = ui.ctx().egui_wants_keyboard_input();
            ui.ctx().input_mut(|i| {
                if i.consume_key(egui::Modifiers::COMMAND, egui::Key::S) {
                    actions.push(Action::Save);
                }
                if !typing && i.consume_key(egui::Modifiers::NONE, egui::Key::R) {
                    actions.push(Action::ResetCamera);
                }
                if !typing && live_ref.sim.is_some() {
                    let k = super::sim::TURN_DEG_PER_KEY;
                    for (key, action) in [
                        (egui::Key::Space, SimAction::TogglePlay),
                        (egui::Key::Period, SimAction::Step),
                        (egui::Key::Home, SimAction::Reset),
                        (egui::Key::Num0, SimAction::Straighten),
                        (egui::Key::ArrowLeft, SimAction::Turn(-k, 0.0)),
                        (egui::Key::ArrowRight, SimAction::Turn(k, 0.0)),
                        (egui::Key::ArrowUp, SimAction::Turn(0.0, -k)),
                        (egui::Key::ArrowDown, SimAction::Turn(0.0, k)),
                    ] {
                        while i.consume_key(egui::Modifiers::NONE, key) {
                            actions.push(Action::Sim(action));
                        }
                    }
                }
            });
        });
        r.egui_state.handle_platform_output(&r.window, output.platform_output);
        let pixels_per_point = output.pixels_per_point;
        if output
            .viewport_output
            .get(&egui::ViewportId::ROOT)
            .is_some_and(|v| v.repaint_delay.is_zero())
        {
            r.needs_redraw = true;
        }

        // 3. Apply what the user did (the next frame shows it).
        for action in actions {
            let changed = match action {
                Action::Edit(edit) => live.apply(&edit).map(|s| s != Stage::None).unwrap_or(false),
                Action::Save => match live.save() {
                    Ok(path) => {
                        r.stats.saved = Some(format!("saved {}", path.display()));
                        eprintln!("saved {}", path.display());
                        true
                    }
                    Err(e) => {
                        eprintln!("error: {e}");
                        true
                    }
                },
                Action::Revert => live.revert().is_ok(),
                Action::ResetCamera => {
                    live.reset_camera();
                    true
                }
                Action::Sim(action) => live.sim_action(&r.renderer.gpu, action),
            };
            r.needs_frame |= changed;
        }
        if let Some(cam) = camera {
            live.set_camera(cam);
            r.needs_frame = true;
        }
        if let Some(rect) = viewport_rect {
            let size = (
                (rect.width() * pixels_per_point).round().max(1.0) as u32,
                (rect.height() * pixels_per_point).round().max(1.0) as u32,
            );
            if size != r.viewport_px {
                r.viewport_px = size;
                r.needs_frame = true;
            }
        }

        // 4. Paint into the swapchain.
        let gpu = &r.renderer.gpu;
        let jobs = r.ctx.tessellate(output.shapes, pixels_per_point);
        let mut textures = std::mem::take(&mut output.textures_delta);
        for (id, deltas) in textures.set.drain() {
            for delta in &deltas {
                r.painter.update_texture(&gpu.device, &gpu.queue, id, delta);
            }
        }
        // Freed after painting (or now, when this frame is not painted).
        let free: Vec<egui::TextureId> = textures.free.drain().collect();
        let frame = match r.surface.surface.get_current_texture() {
            wgpu::CurrentSurfaceTexture::Success(t) | wgpu::CurrentSurfaceTexture::Suboptimal(t) => t,
            other => {
                for id in &free {
                    r.painter.free_texture(id);
                }
                r.needs_redraw = true;
                match other {
                    wgpu::CurrentSurfaceTexture::Outdated | wgpu::CurrentSurfaceTexture::Lost => {
                        r.surface.reconfigure(&gpu.device)
                    }
                    wgpu::CurrentSurfaceTexture::Validation => {
                        anyhow::bail!("the window's swapchain reported a validation error")
                    }
                    _ => {}
                }
                return Ok(());
            }
        };
        let screen = egui_wgpu::ScreenDescriptor {
            size_in_pixels: [r.surface.config.width, r.surface.config.height],
            pixels_per_point,
        };
        let last = self.opts.frames.is_some_and(|n| self.frames + 1 >= n);
        let want_shot = last && self.opts.screenshot.is_some();
        // Without COPY_SRC on the swapchain, the screenshot frame is also painted into a copyable twin.
        let twin = (want_shot && !r.surface.copy_src).then(|| {
            gpu.device.create_texture(&wgpu::TextureDescriptor {
                label: Some("comb.view.screenshot.twin"),
                size: frame.texture.size(),
                mip_level_count: 1,
                sample_count: 1,
                dimension: wgpu::TextureDimension::D2,
                format: r.surface.config.format,
                usage: wgpu::TextureUsages::RENDER_ATTACHMENT | wgpu::TextureUsages::COPY_SRC,
                view_formats: &[],
            })
        });
        let mut encoder = gpu.device.create_command_encoder(&wgpu::CommandEncoderDescriptor {
            label: Some("comb.view.egui"),
        });
        let mut commands = r
            .painter
            .update_buffers(&gpu.device, &gpu.queue, &mut encoder, &jobs, &screen);
        let targets: Vec<wgpu::TextureView> = std::iter::once(frame.texture.create_view(&Default::default()))
            .chain(twin.iter().map(|t| t.create_view(&Default::default())))
            .collect();
        for view in &targets {
            let pass = encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
                label: Some("comb.view.egui"),
                color_attachments: &[Some(wgpu::RenderPassColorAttachment {
                    view,
                    depth_slice: None,
                    resolve_target: None,
                    ops: wgpu::Operations {
                        load: wgpu::LoadOp::Clear(wgpu::Color {
                            r: 0.01,
                            g: 0.01,
                            b: 0.015,
                            a: 1.0,
                        }),
                        store: wgpu::StoreOp::Store,
                    },
                })],
                depth_stencil_attachment: None,
                timestamp_writes: None,
                occlusion_query_set: None,
                multiview_mask: None,
            });
            r.painter.render(&mut pass.forget_lifetime(), &jobs, &screen);
        }
        commands.push(encoder.finish());
        gpu.queue.submit(commands);
        let shot = if want_shot {
            Some(surface::read_rgba8(gpu, twin.as_ref().unwrap_or(&frame.texture))?)
        } else {
            None
        };
        r.window.pre_present_notify();
        gpu.queue.present(frame);
        for id in &free {
            r.painter.free_texture(id);
        }

        // 5. Statistics, reload latency, the end of a scripted run.
        self.frames += 1;
        let now = Instant::now();
        let cpu_ms = t0.elapsed().as_secs_f64() * 1e3;
        r.stats.cpu_ms = cpu_ms;
        r.stats.viewport = self.viewport;
        if hair {
            self.hair_frame_ms.push(cpu_ms);
            r.presents.push_back(now);
            while r.presents.len() > 10 {
                r.presents.pop_front();
            }
            // Rendering every frame: presents per second; on demand (idle between frames): the last frame's rate.
            r.stats.fps = match (r.presents.front(), r.presents.len(), r.settings.continuous) {
                (Some(first), n, true) if n >= 2 => (n - 1) as f64 / now.duration_since(*first).as_secs_f64().max(1e-9),
                _ => 1e3 / cpu_ms.max(1e-9),
            };
        }
        let since = |saved: SystemTime| {
            SystemTime::now()
                .duration_since(saved)
                .unwrap_or_default()
                .as_secs_f64()
                * 1e3
        };
        if let Some(saved) = r.latency_pending.take() {
            let ms = since(saved);
            r.stats.reload_ms = Some(ms);
            self.reload_ms.push(ms);
            let what = if r.latency_groom.is_some() {
                " (preview: preset preview)"
            } else {
                ""
            };
            eprintln!("reload: generation {} on screen {ms:.0} ms after the save ({:.0} ms before this {cpu_ms:.0} ms frame){what}", live.generation, ms - cpu_ms);
        } else if let (Some(saved), true, Quality::Groom) = (r.latency_groom, hair, quality) {
            r.latency_groom = None;
            let ms = since(saved);
            r.stats.reload_groom_ms = Some(ms);
            eprintln!("reload: generation {} at the groom's settings on screen {ms:.0} ms after the save ({cpu_ms:.0} ms frame)", live.generation);
        }
        if let (Some(path), Some((w, h, rgba))) = (&self.opts.screenshot, shot) {
            let img = ::image::RgbaImage::from_raw(w, h, rgba)
                .ok_or_else(|| anyhow::anyhow!("screenshot buffer has the wrong size"))?;
            let mut png = Vec::new();
            img.write_to(&mut std::io::Cursor::new(&mut png), ::image::ImageFormat::Png)?;
            if let Some(dir) = path.parent().filter(|d| !d.as_os_str().is_empty() && !d.exists()) {
                std::fs::create_dir_all(dir)?;
            }
            crate::export::atomic::write_atomic(path, &png)
                .map_err(|e| anyhow::anyhow!("cannot write {}: {e}", path.display()))?;
            eprintln!("screenshot {w}x{h} -> {}", path.display());
        }
        if last {
            event_loop.exit();
        }
        Ok(())
    }
}

impl ApplicationHandler<UserEvent> for App {
    fn resumed(&mut self, event_loop: &ActiveEventLoop) {
        if self.running.is_some() {
            return;
        }
        match self.open_window(event_loop) {
            Ok(r) => {
                r.window.request_redraw();
                self.running = Some(r);
                self.restart_watch();
            }
            Err(e) => self.fail(event_loop, e),
        }
    }

    fn user_event(&mut self, _event_loop: &ActiveEventLoop, event: UserEvent) {
        match event {
            UserEvent::FilesChanged => {
                let before = self.live.groom.clone();
                let t = Instant::now();
                let outcome = self.live.reload();
                let reload_ms = t.elapsed().as_secs_f64() * 1e3;
                match &outcome {
                    Reloaded::Swapped(stage) => {
                        let what = super::live::changes(&before, &self.live.groom);
                        let what = if what.is_empty() {
                            "the mesh or hair map".to_string()
                        } else {
                            what.join(", ")
                        };
                        eprintln!(
                            "reload: generation {} ({stage:?}, read and baked in {reload_ms:.0} ms): {what}",
                            self.live.generation
                        )
                    }
                    Reloaded::Kept => eprintln!("reload: error: {}", self.live.file_error.clone().unwrap_or_default()),
                    Reloaded::Unchanged | Reloaded::NoFile => {}
                }
                if let Some(r) = self.running.as_mut() {
                    r.needs_frame |= matches!(outcome, Reloaded::Swapped(_));
                    r.needs_redraw = true;
                    r.window.request_redraw();
                }
                self.restart_watch();
            }
            UserEvent::WatchError(e) => {
                eprintln!("warning: not watching the groom's files: {e}");
                self.live.edit_error = Some(format!("not watching the files: {e}"));
            }
        }
    }

    fn window_event(&mut self, event_loop: &ActiveEventLoop, _id: WindowId, event: WindowEvent) {
        let Some(r) = self.running.as_mut() else { return };
        let response = r.egui_state.on_window_event(&r.window, &event);
        if response.repaint {
            r.needs_redraw = true;
        }
        match event {
            WindowEvent::CloseRequested => event_loop.exit(),
            WindowEvent::Resized(size) => {
                r.surface.resize(&r.renderer.gpu.device, size.width, size.height);
                r.needs_redraw = true;
            }
            WindowEvent::RedrawRequested => {
                if let Err(e) = self.redraw(event_loop) {
                    self.fail(event_loop, e);
                }
            }
            _ => {}
        }
    }

    fn about_to_wait(&mut self, _event_loop: &ActiveEventLoop) {
        if let Some(r) = &self.running {
            if r.settings.continuous
                || r.needs_frame
                || r.needs_redraw
                || r.groom_due
                || self.opts.frames.is_some()
                || self.live.sim_playing()
            {
                r.window.request_redraw();
            }
        }
    }
}

impl App {
    /// Guides, strands and vertices on screen.
    pub fn live_counts(&self) -> (u64, u64, u64) {
        self.live.counts()
    }
}
