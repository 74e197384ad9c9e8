//! The side panel (thesis 4.6, Table 4.6): the groom on screen, frame statistics and the reload state in; egui widgets generated from the schema table (ranges, units, docs) and the user's actions (edits, save, revert, camera reset) out.
//!
//! The sections follow the seed's GUI: output, settings, light, hair attributes; every
//! other schema field is under "More fields". Which fields a section shows and what
//! they are called is presentation; their type, range, unit and description come from
//! `schema::fields()` and nowhere else.

use super::live::{choice_value, Edit, Live, Quality, SimAction};
use crate::groom::schema::{self, FieldSpec, Groom};

/// The settings section (thesis: show the scalp, zoom sensitivity).
pub const SETTINGS: &[&str] = &["scalp.visible", "camera.zoom_sensitivity"];
/// The light section (thesis "Light Details").
pub const LIGHT: &[&str] = &[
    "light.position",
    "light.color",
    "light.intensity",
    "shadows.enabled",
    "shadows.intensity",
];
/// The hair section (thesis "Hair Attributes", Table 4.6).
pub const HAIR: &[&str] = &[
    "hair_type",
    "shading.model",
    "transparency.method",
    "transparency.layers",
    "guides.count",
    "strands.per_guide",
    "strands.vertices",
    "strands.max_length",
    "strands.radius",
    "strands.spread",
    "strands.color",
    "strands.color_variation",
    "strands.noise_amplitude",
    "strands.noise_frequency",
    "strands.opacity",
    "shading.ka",
    "shading.kd",
    "shading.ks",
    "shading.alpha_r",
    "shading.beta_r",
    "shading.kajiya_kay_p",
];

/// The styling section: every field of the styling stages, in the order they run (bake, then interpolation).
pub const STYLING: &[&str] = &[
    "length.keep",
    "length.variation",
    "comb.strength",
    "comb.toward",
    "comb.vector",
    "comb.root_blend",
    "comb.parting",
    "comb.part_origin",
    "gravity.strength",
    "gravity.stiffness_ratio",
    "gravity.direction",
    "collision.enabled",
    "collision.margin",
    "clump.strength",
    "clump.shape",
    "curl.radius",
    "curl.frequency",
    "curl.start",
    "curl.phase_variation",
    "frizz.amplitude",
    "frizz.frequency",
];

/// The seed's label for a field (Table 4.6), or its schema path.
pub fn label(path: &str) -> &str {
    match path {
        "scalp.visible" => "Show scalp mesh",
        "camera.zoom_sensitivity" => "Zoom sensitivity",
        "light.position" => "Light position",
        "light.color" => "Light colour",
        "light.intensity" => "Light intensity",
        "shadows.enabled" => "Shadows",
        "shadows.intensity" => "Shadow intensity",
        "hair_type" => "Hair type",
        "shading.model" => "Shader",
        "transparency.method" => "Transparency",
        "transparency.layers" => "Peel layers",
        "guides.count" => "Guide hairs",
        "strands.per_guide" => "Strands per guide hair",
        "strands.vertices" => "Vertices per strand",
        "strands.max_length" => "Max length",
        "strands.radius" => "Hair radius",
        "strands.spread" => "Group spread",
        "strands.color" => "Hair colour",
        "strands.color_variation" => "Colour variation",
        "strands.noise_amplitude" => "Noise amplitude",
        "strands.noise_frequency" => "Noise frequency",
        "strands.opacity" => "Opacity",
        "shading.ka" => "Ambient (ka)",
        "shading.kd" => "Diffuse (kd)",
        "shading.ks" => "Specular (ks)",
        "shading.alpha_r" => "Longitudinal shift (alpha_R)",
        "shading.beta_r" => "Longitudinal width (beta_R)",
        "shading.kajiya_kay_p" => "Kajiya-Kay exponent (p)",
        other => other,
    }
}

/// Frame statistics shown under "Output".
#[derive(Clone, Debug, Default)]
pub struct Stats {
    /// Hair frames per second over the last second.
    pub fps: f64,
    /// CPU time of the last window frame (stages, hair frame, panel, present), ms.
    pub cpu_ms: f64,
    /// The last hair frame's passes: name and ms (GPU-timed where the adapter has timestamps).
    pub passes: Vec<(String, f64)>,
    /// The last hair frame's level of detail: strands drawn of the groom's (over every placement), and each
    /// placement's decision as `--explain` words it.
    pub lod: (u64, u64, Vec<String>),
    /// The adapter in use.
    pub adapter: String,
    /// Viewport size in pixels.
    pub viewport: (u32, u32),
    /// Save to first new frame of the last reload, ms.
    pub reload_ms: Option<f64>,
    /// Save to the frame at the groom's own settings of the last reload that showed a preview first, ms.
    pub reload_groom_ms: Option<f64>,
    /// The settings of the frame on screen.
    pub quality: Quality,
    /// The last successful save: the file, as a message.
    pub saved: Option<String>,
}

/// Viewer-only settings (not in the groom).
#[derive(Clone, Debug)]
pub struct Settings {
    /// Render the hair every frame (frame rate shown); off renders only after a change.
    pub continuous: bool,
    /// After a change, a preview first when the groom's own frame is slow (not while rendering every frame).
    pub progressive: bool,
}

/// What the user asked for in the panel.
#[derive(Clone, Debug, PartialEq)]
pub enum Action {
    /// Change a field.
    Edit(Edit),
    /// Write the groom back to its file.
    Save,
    /// Drop unsaved edits.
    Revert,
    /// Camera back to the file's.
    ResetCamera,
    /// Drive the live simulation.
    Sim(SimAction),
}

fn is_colour(spec: &FieldSpec) -> bool {
    matches!(spec.unit, "sRGB" | "linear RGB") && spec.ty == <[f32; 3] as schema::Numeric>::TYPE
}

fn hover(spec: &FieldSpec) -> String {
    let mut text = format!("{}\n{}", spec.path, spec.doc);
    if let Some((lo, hi)) = spec.range {
        text += &format!(
            "\nrange {lo} ..= {hi}{}",
            if spec.unit.is_empty() {
                String::new()
            } else {
                format!(" {}", spec.unit)
            }
        );
    } else if !spec.choices.is_empty() {
        text += &format!("\none of {}", spec.choices.join(", "));
    }
    text
}

/// One numeric component: a slider over the schema range, or a drag value when the range is too wide for a slider.
fn number(ui: &mut egui::Ui, spec: &FieldSpec, value: &mut f64, text: &str) -> bool {
    let Some((lo, hi)) = spec.range else { return false };
    let suffix = if spec.unit.is_empty() || spec.unit == "count" || is_colour(spec) {
        String::new()
    } else {
        format!(" {}", spec.unit)
    };
    let wide = hi - lo > 1000.0;
    let response = if wide {
        let speed = (value.abs() * 0.01).max(if spec.integer { 1.0 } else { 0.01 });
        let mut drag = egui::DragValue::new(value).range(lo..=hi).speed(speed).suffix(suffix);
        if spec.integer {
            drag = drag.fixed_decimals(0);
        }
        ui.horizontal(|ui| {
            let r = ui.add(drag);
            if !text.is_empty() {
                ui.label(text);
            }
            r
        })
        .inner
    } else {
        let mut slider = egui::Slider::new(value, lo..=hi).suffix(suffix).text(text);
        if spec.integer {
            slider = slider.integer();
        }
        if lo > 0.0 && hi / lo >= 100.0 {
            slider = slider.logarithmic(true);
        }
        ui.add(slider)
    };
    response.changed()
}

/// The widgets of one schema field; returns the edit when the user changed it.
pub fn field(ui: &mut egui::Ui, spec: &FieldSpec, g: &Groom, dirty: bool) -> Option<Edit> {
    let name = label(spec.path);
    let title = if dirty { format!("{name} *") } else { name.to_string() };
    if let Some(get) = spec.get {
        let mut values = get(g);
        let before = values.clone();
        let mut changed = false;
        ui.label(&title).on_hover_text(hover(spec));
        if is_colour(spec) && values.len() == 3 {
            ui.horizontal(|ui| {
                if spec.unit == "sRGB" {
                    let mut rgb = [0u8; 3];
                    for (c, v) in rgb.iter_mut().zip(&values) {
                        *c = (v.clamp(0.0, 1.0) * 255.0).round() as u8;
                    }
                    if ui.color_edit_button_srgb(&mut rgb).changed() {
                        values = rgb.iter().map(|&c| c as f64 / 255.0).collect();
                        changed = true;
                    }
                } else {
                    let mut rgb = [values[0] as f32, values[1] as f32, values[2] as f32];
                    if ui.color_edit_button_rgb(&mut rgb).changed() {
                        values = rgb.iter().map(|&c| c as f64).collect();
                        changed = true;
                    }
                }
                ui.weak(spec.unit);
            });
        }
        let names: &[&str] = if values.len() == 3 {
            if is_colour(spec) {
                &["R", "G", "B"]
            } else {
                &["x", "y", "z"]
            }
        } else {
            &[""]
        };
        for (v, n) in values.iter_mut().zip(names) {
            changed |= number(ui, spec, v, n);
        }
        return (changed && values != before).then_some(Edit::Numeric(spec.path, values));
    }
    if spec.choices.is_empty() {
        // Paths and lists (scalp.mesh, outputs.layers): shown, edited in the file.
        ui.label(&title).on_hover_text(hover(spec));
        ui.weak(choice_value(g, spec.path));
        return None;
    }
    let current = choice_value(g, spec.path);
    if spec.ty == "bool" {
        let mut on = current == "true";
        let changed = ui.checkbox(&mut on, &title).on_hover_text(hover(spec)).changed();
        return changed.then(|| Edit::Choice(spec.path, on.to_string()));
    }
    let mut chosen = current.clone();
    ui.horizontal(|ui| {
        egui::ComboBox::from_id_salt(spec.path)
            .selected_text(chosen.clone())
            .show_ui(ui, |ui| {
                for choice in spec.choices {
                    ui.selectable_value(&mut chosen, choice.to_string(), *choice);
                }
            });
        ui.label(&title).on_hover_text(hover(spec));
    });
    (chosen != current).then_some(Edit::Choice(spec.path, chosen))
}

fn section(ui: &mut egui::Ui, paths: &[&str], live: &Live, actions: &mut Vec<Action>) {
    for path in paths {
        if let Some(spec) = schema::field(path) {
            if let Some(edit) = field(ui, spec, &live.groom, live.dirty.contains(spec.path)) {
                actions.push(Action::Edit(edit));
            }
        }
    }
}

/// The fields no section shows (the viewer ignores `outputs.*`: it renders at the viewport size).
pub fn other_fields() -> Vec<&'static FieldSpec> {
    schema::fields()
        .iter()
        .filter(|f| {
            !SETTINGS.contains(&f.path)
                && !LIGHT.contains(&f.path)
                && !HAIR.contains(&f.path)
                && !STYLING.contains(&f.path)
                && !f.path.starts_with("outputs.")
        })
        .collect()
}

/// The live simulation's state and buttons (shown with `dynamics.enabled`).
fn simulation(ui: &mut egui::Ui, live: &Live, actions: &mut Vec<Action>) {
    let Some(sim) = &live.sim else {
        ui.weak("starting...");
        return;
    };
    ui.horizontal(|ui| {
        let play = if sim.playing { "Pause (Space)" } else { "Play (Space)" };
        if ui.button(play).clicked() {
            actions.push(Action::Sim(SimAction::TogglePlay));
        }
        if ui.button("Step (.)").clicked() {
            actions.push(Action::Sim(SimAction::Step));
        }
        if ui.button("Reset (Home)").clicked() {
            actions.push(Action::Sim(SimAction::Reset));
        }
    });
    let d = &live.groom.dynamics;
    egui::Grid::new("comb.view.sim").num_columns(2).show(ui, |ui| {
        let mut row = |k: &str, v: String| {
            ui.label(k);
            ui.monospace(v);
            ui.end_row();
        };
        row(
            "Frame",
            format!("{} ({:.2} s)", sim.frame, (sim.frame - sim.start_frame) as f32 / d.fps),
        );
        row(
            "Step",
            format!("{} x 1/{} s a frame", d.substeps, d.fps * d.substeps as f32),
        );
        row(
            "Speed",
            if sim.playing {
                format!("{:.2}x real time", sim.speed)
            } else {
                "paused".into()
            },
        );
        row(
            "Head turn",
            format!("yaw {:.0}, pitch {:.0} deg", sim.turn_deg[0], sim.turn_deg[1]),
        );
    });
    ui.horizontal(|ui| {
        if ui.button("Head straight (0)").clicked() {
            actions.push(Action::Sim(SimAction::Straighten));
        }
        ui.weak("turn: arrow keys, Shift+drag");
    });
}

/// Draw the panel; returns what the user asked for this frame.
pub fn show(ui: &mut egui::Ui, live: &Live, stats: &Stats, settings: &mut Settings) -> Vec<Action> {
    let mut actions = Vec::new();
    egui::ScrollArea::vertical().auto_shrink([false, false]).show(ui, |ui| {
        ui.heading("comb view");
        ui.weak(live.path().map(|p| p.display().to_string()).unwrap_or_else(|| "embedded default groom".into()));
        if let Some(e) = &live.file_error {
            ui.colored_label(egui::Color32::from_rgb(255, 110, 100), format!("error: {e}"));
            ui.weak(format!("showing the last good groom (generation {}) until the next valid save", live.generation));
        }
        if let Some(e) = &live.edit_error {
            ui.colored_label(egui::Color32::from_rgb(255, 170, 80), e);
        }
        ui.horizontal(|ui| {
            let can_save = live.can_save();
            let save = ui.add_enabled(can_save.is_ok(), egui::Button::new("Save (Ctrl+S)"));
            if save.clicked() {
                actions.push(Action::Save);
            }
            if let Err(why) = can_save {
                save.on_disabled_hover_text(why);
            }
            if ui.add_enabled(!live.dirty.is_empty(), egui::Button::new("Revert")).clicked() {
                actions.push(Action::Revert);
            }
            if ui.button("Reset camera (R)").clicked() {
                actions.push(Action::ResetCamera);
            }
        });
        if live.dirty.is_empty() {
            ui.weak(stats.saved.clone().unwrap_or_else(|| "no unsaved edits".into()));
        } else {
            ui.weak(format!("unsaved: {}", live.dirty.iter().copied().collect::<Vec<_>>().join(", ")));
        }
        ui.separator();

        egui::CollapsingHeader::new("Output").default_open(true).show(ui, |ui| {
            let (guides, strands, vertices) = live.counts();
            ui.label(format!("On screen: {}", stats.quality.describe()));
            egui::Grid::new("comb.view.output").num_columns(2).show(ui, |ui| {
                let mut row = |k: &str, v: String| {
                    ui.label(k);
                    ui.monospace(v);
                    ui.end_row();
                };
                row("Frame rate", format!("{:.2} fps", stats.fps));
                row("CPU frame time", format!("{:.1} ms", stats.cpu_ms));
                row("Hair passes", format!("{:.1} ms", stats.passes.iter().filter(|(name, _)| name != "readback").map(|(_, ms)| ms).sum::<f64>()));
                row("Guide hairs", guides.to_string());
                row("Total strands", strands.to_string());
                row("Vertices", vertices.to_string());
                row("Viewport", format!("{} x {}", stats.viewport.0, stats.viewport.1));
                row("Generation", live.generation.to_string());
                row("Reload latency", stats.reload_ms.map(|ms| format!("{ms:.0} ms (save to frame)")).unwrap_or_else(|| "-".into()));
                if let Some(ms) = stats.reload_groom_ms {
                    row("  groom's settings", format!("{ms:.0} ms (save to frame)"));
                }
                if let Some(ms) = live.bake_ms {
                    row("Last bake", format!("{ms:.1} ms"));
                }
            });
            ui.label("Adapter");
            ui.weak(&stats.adapter);
            let (drawn, all, placements) = &stats.lod;
            egui::CollapsingHeader::new(format!("Level of detail: {drawn} of {all} strands drawn"))
                .default_open(false)
                .show(ui, |ui| {
                    for line in placements {
                        ui.weak(line);
                    }
                });
            egui::CollapsingHeader::new("Passes (last hair frame)").default_open(false).show(ui, |ui| {
                egui::Grid::new("comb.view.passes").num_columns(2).show(ui, |ui| {
                    for (name, ms) in &stats.passes {
                        ui.monospace(name);
                        ui.monospace(format!("{ms:8.2} ms"));
                        ui.end_row();
                    }
                });
            });
        });
        if live.groom.dynamics.enabled {
            egui::CollapsingHeader::new("Simulation").default_open(true).show(ui, |ui| simulation(ui, live, &mut actions));
        }
        egui::CollapsingHeader::new("Settings").default_open(true).show(ui, |ui| {
            section(ui, SETTINGS, live, &mut actions);
            ui.checkbox(&mut settings.continuous, "Render every frame").on_hover_text("off: render the hair only after a change (the panel stays responsive on slow adapters)");
            ui.checkbox(&mut settings.progressive, "Preview first").on_hover_text("after a change, show the preview preset's frame first when the groom's own frame is slow (over 150 ms), then the groom's own settings when idle");
        });
        egui::CollapsingHeader::new("Light").default_open(true).show(ui, |ui| section(ui, LIGHT, live, &mut actions));
        egui::CollapsingHeader::new("Hair attributes").default_open(true).show(ui, |ui| section(ui, HAIR, live, &mut actions));
        egui::CollapsingHeader::new("Styling").default_open(false).show(ui, |ui| section(ui, STYLING, live, &mut actions));
        egui::CollapsingHeader::new("More fields").default_open(false).show(ui, |ui| {
            for spec in other_fields() {
                if let Some(edit) = field(ui, spec, &live.groom, live.dirty.contains(spec.path)) {
                    actions.push(Action::Edit(edit));
                }
            }
        });
    });
    actions
}
