//! The tool windows: one interface ([`ToolWindow`]: open, poll, show → action) and one
//! registry ([`Tools`]) the frame loop and the side panel read.
//!
//! A tool window is a type that implements [`ToolWindow`] in its own module and one line in
//! [`Tools::default`]'s list: the side panel draws its launcher, the frame loop polls its
//! background work (time slices in the browser) and draws it while open, and the app carries
//! out what it asks ([`ToolAction`]).

use crate::any::AsAny;
use std::time::Duration;

use brazo_sim::Scenario;

use crate::functions_panel::{self, FunctionsUi};
use crate::law_editor::{self, LawEditorUi};
use crate::roa::{self, RoaUi};
use crate::runner::Runner;
use crate::scan::{self, ScanUi};
use crate::seeds_panel::{self, SeedsUi};

/// What a tool window is given each frame.
pub struct ToolContext<'a> {
    /// The selected run (its scenario is what the tools work on).
    pub runner: &'a Runner,
    /// How long this frame's background work may take where it runs on the page's thread
    /// (the browser): [`crate::jobs::slice_budget`] of the last frame's interval.
    pub budget: Duration,
}

/// What a tool window asks of the app after its frame.
pub enum ToolAction {
    /// Load this scenario into the main views (a map cell's start).
    Load(Box<Scenario>),
    /// Load what a Seeds item names.
    Seed(brazo_sim::seeds::Load),
    /// Retune the run's law live, as a slider does (the law editor's valid edit).
    Retune(Box<brazo_sim::control::ControllerConfig>),
}

/// When a tool's background work wants the next frame.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Repaint {
    /// Idle.
    No,
    /// At once (the browser's time slices run in frames).
    Now,
    /// After a while (worker threads compute: the window shows their progress).
    After(Duration),
}

impl Repaint {
    /// The sooner of two.
    pub fn max(self, other: Repaint) -> Repaint {
        match (self, other) {
            (Repaint::Now, _) | (_, Repaint::Now) => Repaint::Now,
            (Repaint::After(a), Repaint::After(b)) => Repaint::After(a.min(b)),
            (Repaint::After(a), Repaint::No) | (Repaint::No, Repaint::After(a)) => {
                Repaint::After(a)
            }
            (Repaint::No, Repaint::No) => Repaint::No,
        }
    }
}

/// The side panel's button of a tool window.
pub struct Launcher {
    pub label: &'static str,
    pub hint: &'static str,
}

/// A window over the views with work of its own.
pub trait ToolWindow: AsAny {
    /// Its button in the side panel.
    fn launcher(&self) -> Launcher;
    /// Whether the window is shown.
    fn is_open(&self) -> bool;
    /// Shows or hides the window.
    fn set_open(&mut self, open: bool);
    /// The launcher's click: opens the window (a help window toggles instead).
    fn launch(&mut self) {
        self.set_open(true);
    }
    /// Background work, every frame whether open or not (a job started in the window goes
    /// on when it is closed); when it wants the next frame.
    fn poll(&mut self, cx: &ToolContext<'_>) -> Repaint {
        let _ = cx;
        Repaint::No
    }
    /// Draws the window (called only while it is open); what it asks of the app.
    fn show(&mut self, ctx: &egui::Context, cx: &ToolContext<'_>) -> Option<ToolAction>;
}

/// The tool windows, in their launchers' order.
pub struct Tools {
    list: Vec<Box<dyn ToolWindow>>,
}

impl Default for Tools {
    fn default() -> Self {
        Self::new(vec![
            Box::new(SeedsUi::default()),
            Box::new(ScanUi::default()),
            Box::new(RoaUi::default()),
            Box::new(LawEditorUi::default()),
            Box::new(HelpUi::default()),
            Box::new(FunctionsUi::default()),
        ])
    }
}

impl Tools {
    /// The tool windows `list`, in their launchers' order.
    pub fn new(list: Vec<Box<dyn ToolWindow>>) -> Self {
        Self { list }
    }

    /// The tool of type `T`, if listed.
    pub fn get<T: ToolWindow>(&self) -> Option<&T> {
        self.list.iter().find_map(|t| (**t).as_any().downcast_ref())
    }

    /// The tool of type `T`, if listed.
    pub fn get_mut<T: ToolWindow>(&mut self) -> Option<&mut T> {
        self.list
            .iter_mut()
            .find_map(|t| (**t).as_any_mut().downcast_mut())
    }

    /// Opens the tool of type `T`, if listed.
    pub fn open<T: ToolWindow>(&mut self) {
        if let Some(t) = self.get_mut::<T>() {
            t.set_open(true);
        }
    }

    /// The launchers' row: one button a tool.
    pub fn launchers_ui(&mut self, ui: &mut egui::Ui) {
        ui.horizontal_wrapped(|ui| {
            for tool in &mut self.list {
                let l = tool.launcher();
                if ui.button(l.label).on_hover_text(l.hint).clicked() {
                    tool.launch();
                }
            }
        });
    }

    /// Whether each tool's window is open, in the list's order.
    pub fn open_states(&self) -> Vec<bool> {
        self.list.iter().map(|t| t.is_open()).collect()
    }

    /// Draws, in this frame, the windows opened since `before` ([`Self::open_states`]) — by
    /// an action of another tool, so that the window shows in the frame of the click that
    /// asked for it. Returns what they ask.
    pub fn show_opened(
        &mut self,
        ctx: &egui::Context,
        cx: &ToolContext<'_>,
        before: &[bool],
    ) -> Vec<ToolAction> {
        let mut actions = Vec::new();
        for (tool, was) in self.list.iter_mut().zip(before) {
            if tool.is_open() && !was {
                actions.extend(tool.show(ctx, cx));
            }
        }
        actions
    }

    /// One frame of every tool: its background work, then its window while open. Returns
    /// the actions asked, in the list's order, and when the next frame is wanted.
    pub fn frame(
        &mut self,
        ctx: &egui::Context,
        cx: &ToolContext<'_>,
    ) -> (Vec<ToolAction>, Repaint) {
        let mut actions = Vec::new();
        let mut repaint = Repaint::No;
        for tool in &mut self.list {
            repaint = repaint.max(tool.poll(cx));
            if tool.is_open() {
                actions.extend(tool.show(ctx, cx));
            }
        }
        (actions, repaint)
    }
}

impl ToolWindow for LawEditorUi {
    fn launcher(&self) -> Launcher {
        Launcher {
            label: "Your own law…",
            hint: "type a control law and its Lyapunov candidate V (V̇ computed), or turn the running law into text; each valid edit retunes the run live",
        }
    }

    fn is_open(&self) -> bool {
        self.open
    }

    fn set_open(&mut self, open: bool) {
        self.open = open;
    }

    fn show(&mut self, ctx: &egui::Context, cx: &ToolContext<'_>) -> Option<ToolAction> {
        law_editor::law_editor_window(ctx, self, cx.runner)
            .map(|config| ToolAction::Retune(Box::new(config)))
    }
}

impl ToolWindow for ScanUi {
    fn launcher(&self) -> Launcher {
        Launcher {
            label: "Scan a parameter…",
            hint: "run this scenario for N values of one key, in the background, and plot a metric against it",
        }
    }

    fn is_open(&self) -> bool {
        self.open
    }

    fn set_open(&mut self, open: bool) {
        self.open = open;
    }

    fn poll(&mut self, cx: &ToolContext<'_>) -> Repaint {
        match &mut self.job {
            Some(job) => {
                job.poll(cx.budget);
                if job.finished() {
                    Repaint::No
                } else {
                    Repaint::Now
                }
            }
            None => Repaint::No,
        }
    }

    fn show(&mut self, ctx: &egui::Context, cx: &ToolContext<'_>) -> Option<ToolAction> {
        scan::scan_window(ctx, self, cx.runner.scenario());
        None
    }
}

impl ToolWindow for RoaUi {
    fn launcher(&self) -> Launcher {
        Launcher {
            label: "Region of attraction…",
            hint: "settling time from every initial (q1, q2), computed live for the current law and gains; click a cell to run that start",
        }
    }

    fn is_open(&self) -> bool {
        self.open
    }

    fn set_open(&mut self, open: bool) {
        self.open = open;
    }

    fn poll(&mut self, cx: &ToolContext<'_>) -> Repaint {
        if !RoaUi::poll(self, cx.runner.scenario(), cx.budget) {
            Repaint::No
        } else if cfg!(target_arch = "wasm32") {
            // In the browser every frame brings a time slice.
            Repaint::Now
        } else {
            // Natively the workers compute: look again in a while, not every frame.
            Repaint::After(Duration::from_millis(100))
        }
    }

    fn show(&mut self, ctx: &egui::Context, cx: &ToolContext<'_>) -> Option<ToolAction> {
        roa::roa_window(ctx, self, cx.runner.scenario())
            .map(|roa::RoaAction::Start(sc)| ToolAction::Load(Box::new(sc)))
    }
}

impl ToolWindow for SeedsUi {
    fn launcher(&self) -> Launcher {
        Launcher {
            label: "Seeds…",
            hint: "every table and figure of both seeds: load one, see the seed's numbers beside Brazo's",
        }
    }

    fn is_open(&self) -> bool {
        self.open
    }

    fn set_open(&mut self, open: bool) {
        self.open = open;
    }

    fn poll(&mut self, cx: &ToolContext<'_>) -> Repaint {
        if SeedsUi::poll(self, cx.budget) {
            Repaint::Now
        } else {
            Repaint::No
        }
    }

    fn show(&mut self, ctx: &egui::Context, _cx: &ToolContext<'_>) -> Option<ToolAction> {
        seeds_panel::seeds_window(ctx, self)
            .map(|seeds_panel::SeedsAction::Load(load)| ToolAction::Seed(load))
    }
}

impl ToolWindow for FunctionsUi {
    fn launcher(&self) -> Launcher {
        Launcher {
            label: "Figures 1-2…",
            hint: "seed 003: the bounded function f, the gain shapes (17)-(19) and the P/D terms with the current parameters; peak torques against the motor limits",
        }
    }

    fn is_open(&self) -> bool {
        self.open
    }

    fn set_open(&mut self, open: bool) {
        self.open = open;
    }

    fn show(&mut self, ctx: &egui::Context, cx: &ToolContext<'_>) -> Option<ToolAction> {
        functions_panel::functions_window(ctx, self, cx.runner);
        None
    }
}

/// The keyboard shortcuts' window.
#[derive(Default)]
pub struct HelpUi {
    pub open: bool,
}

impl ToolWindow for HelpUi {
    fn launcher(&self) -> Launcher {
        Launcher {
            label: "Shortcuts",
            hint: "the keyboard shortcuts (F1 or ?)",
        }
    }

    fn is_open(&self) -> bool {
        self.open
    }

    fn set_open(&mut self, open: bool) {
        self.open = open;
    }

    fn launch(&mut self) {
        self.open = !self.open;
    }

    fn show(&mut self, ctx: &egui::Context, _cx: &ToolContext<'_>) -> Option<ToolAction> {
        egui::Window::new("Keyboard shortcuts")
            .open(&mut self.open)
            .resizable(false)
            .show(ctx, |ui| {
                egui::Grid::new("shortcuts").num_columns(2).show(ui, |ui| {
                    for (key, what) in crate::controls::SHORTCUTS {
                        ui.label(egui::RichText::new(key).strong());
                        ui.label(what);
                        ui.end_row();
                    }
                });
                ui.weak("Keys act when no text field has the keyboard.");
            });
        None
    }
}
