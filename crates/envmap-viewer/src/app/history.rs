//! Undo and redo of the settings (Ctrl-Z, Ctrl-Shift-Z or Ctrl-Y, and the panel's
//! arrows), on egui's [`Undoer`]: a state that has stayed the same for a quarter of a
//! second becomes an undo point, so a slider's drag is one step, not a hundred.
//!
//! What is undone is what the panel sets. The camera is not (orbiting is looking, not
//! editing, as in Blender), nor is whether the panel is shown, the Render size, the
//! resolution scale (how fast to draw, not what) or which model file is open. An environment comes back by loading it again (from the recent
//! ones when it was shown lately); until it is on screen the history waits, so that the
//! load's arrival is not taken for a new edit that would drop the redo steps.

use super::ViewerApp;
use crate::settings::{ObjectChoice, Settings};
use egui::util::undoer::{self, Undoer};

/// The settings' history, and a restore under way.
pub(crate) struct History {
    undoer: Undoer<Settings>,
    // Whether there was something to undo and to redo at the end of the last frame (the
    // panel's buttons, drawn before this frame's state is taken).
    can: (bool, bool),
    // Settings restored by an undo or redo whose environment is still loading.
    restoring: Option<Settings>,
}

impl Default for History {
    fn default() -> Self {
        let settings = undoer::Settings { stable_time: 0.25, ..Default::default() };
        History { undoer: Undoer::with_settings(settings), can: (false, false), restoring: None }
    }
}

/// `kept` with what the history does not hold (see the module's docs) taken from `from`.
fn unheld_from(kept: Settings, from: &Settings) -> Settings {
    Settings {
        camera: from.camera,
        side_panel: from.side_panel,
        render_size: from.render_size,
        resolution_scale: from.resolution_scale,
        auto_resolution: from.auto_resolution,
        model: from.model.clone(),
        ..kept
    }
}

/// The part of `s` that the history keeps (the rest as by default).
fn undoable(s: &Settings) -> Settings {
    unheld_from(s.clone(), &Settings::default())
}

impl ViewerApp {
    /// Once a frame, after the UI: take the settings as they now are into the history.
    pub(super) fn record_history(&mut self, ctx: &egui::Context) {
        if let Some(target) = self.history.restoring.take() {
            if self.loading_env.is_some() || self.ready.is_some() {
                self.history.restoring = Some(target);
                return;
            }
            // The environment is on screen (or failed to load, and the one shown stays):
            // apply the rest again, over what the arrival changed (the room's probe).
            let env = self.settings.env.clone();
            self.apply_restored(Settings { env, ..target });
        }
        let now = ctx.input(|i| i.time);
        let state = undoable(&self.settings);
        self.history.undoer.feed_state(now, &state);
        self.history.can = (self.history.undoer.has_undo(&state), self.history.undoer.has_redo(&state));
        if self.history.undoer.is_in_flux() {
            // Without a frame after the change settles, no undo point would be made.
            ctx.request_repaint_after(std::time::Duration::from_millis(300));
        }
    }

    /// Whether there is something to undo.
    pub fn can_undo(&self) -> bool {
        self.history.undoer.has_undo(&undoable(&self.settings))
    }

    /// Whether there is something to redo.
    pub fn can_redo(&self) -> bool {
        self.history.undoer.has_redo(&undoable(&self.settings))
    }

    /// Go back one step.
    pub fn undo(&mut self) {
        let state = undoable(&self.settings);
        if let Some(target) = self.history.undoer.undo(&state).cloned() {
            self.restore(target, "undone");
        }
    }

    /// Go forward one step.
    pub fn redo(&mut self) {
        let state = undoable(&self.settings);
        if let Some(target) = self.history.undoer.redo(&state).cloned() {
            self.restore(target, "redone");
        }
    }

    /// Show `target`, loading its environment if another is on screen.
    fn restore(&mut self, target: Settings, what: &str) {
        self.status = Some(what.to_string());
        if target.env != self.settings.env {
            let now = self.ctx.input(|i| i.time);
            self.load(&self.ctx.clone(), target.env.clone(), now);
            self.history.restoring = Some(target.clone());
        }
        let env = self.settings.env.clone();
        self.apply_restored(Settings { env, ..target });
        self.ctx.request_repaint();
    }

    /// Take over `target`, keeping what the history does not hold.
    fn apply_restored(&mut self, target: Settings) {
        let mut next = unheld_from(target, &self.settings);
        if next.object == ObjectChoice::Model && self.model.is_none() {
            next.object = ObjectChoice::Sphere;
        }
        if next.object != self.settings.object {
            self.settings.object = next.object;
            next.camera = self.framed(next.camera);
        }
        self.settings = next;
    }

    /// The undo and redo arrows at the panel's top.
    pub(super) fn history_buttons(&mut self, ui: &mut egui::Ui) {
        let (undo, redo) = self.history.can;
        if ui.add_enabled(redo, egui::Button::new("Redo").small()).on_hover_text("Ctrl-Shift-Z").clicked() {
            self.redo();
        }
        if ui.add_enabled(undo, egui::Button::new("Undo").small()).on_hover_text("Ctrl-Z").clicked() {
            self.undo();
        }
    }
}
