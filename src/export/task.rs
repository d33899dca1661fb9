//! File > Export on a background thread: the document is taken as it is when the export starts,
//! the editor keeps drawing, the dialog reads the progress and can cancel.

use std::path::PathBuf;
use std::sync::atomic::{AtomicBool, AtomicU32, Ordering};
use std::sync::{Arc, Condvar, Mutex, PoisonError};
use std::thread::JoinHandle;

use bevy::prelude::*;

use super::job::ExportRequest;
use crate::document::DocumentSettings;

/// A running export.
#[derive(Debug)]
struct Running {
    done: Arc<AtomicU32>,
    total: Arc<AtomicU32>,
    passes: Arc<AtomicU32>,
    cancel: Arc<AtomicBool>,
    thread: JoinHandle<Result<(), String>>,
    outputs: Vec<PathBuf>,
}

/// Frames an export may render, handed out by whoever drives it (tests), so what the dialog
/// shows follows the frames they run and not the speed of the machine. After each frame the
/// export waits for a step, or for Cancel.
#[derive(Debug, Default)]
pub struct ExportSteps {
    state: Mutex<StepState>,
    changed: Condvar,
}

#[derive(Debug, Default)]
struct StepState {
    allowed: u32,
    waiting: bool,
    stopped: bool,
}

impl ExportSteps {
    /// Lets the export render `frames` more frames.
    pub fn allow(&self, frames: u32) {
        self.update(|s| s.allowed = s.allowed.saturating_add(frames));
    }

    /// Blocks until the export waits for a step or has ended.
    pub fn until_waiting(&self) {
        let mut state = self.state.lock().unwrap_or_else(PoisonError::into_inner);
        while !(state.stopped || state.waiting && state.allowed == 0) {
            state = self
                .changed
                .wait(state)
                .unwrap_or_else(PoisonError::into_inner);
        }
    }

    fn take(&self, cancel: &AtomicBool) {
        let mut state = self.state.lock().unwrap_or_else(PoisonError::into_inner);
        state.waiting = true;
        self.changed.notify_all();
        while state.allowed == 0 && !cancel.load(Ordering::Relaxed) {
            state = self
                .changed
                .wait(state)
                .unwrap_or_else(PoisonError::into_inner);
        }
        state.allowed = state.allowed.saturating_sub(1);
        state.waiting = false;
    }

    fn update(&self, change: impl FnOnce(&mut StepState)) {
        change(&mut self.state.lock().unwrap_or_else(PoisonError::into_inner));
        self.changed.notify_all();
    }
}

/// How the last export ended.
#[derive(Clone, Debug, PartialEq)]
pub enum ExportOutcome {
    /// Written: these files or folder.
    Written(Vec<PathBuf>),
    /// Cancelled; nothing was left behind.
    Cancelled,
    /// Refused or failed, with the message.
    Failed(String),
}

/// The export dialog's task: at most one export at a time.
#[derive(Resource, Debug)]
pub struct ExportTask {
    running: Option<Running>,
    /// How the last export ended, until the next starts.
    pub outcome: Option<ExportOutcome>,
    /// Whether the dialog is shown.
    pub dialog_open: bool,
    /// Where the dialog keeps its last choices between sessions ([`super::prefs`]); `None`
    /// keeps them for this session only. Read when the dialog first opens.
    pub prefs_file: Option<PathBuf>,
    /// When set, exports wait for these steps between frames (see [`ExportSteps`]).
    pub steps: Option<Arc<ExportSteps>>,
}

impl Default for ExportTask {
    fn default() -> Self {
        Self {
            running: None,
            outcome: None,
            dialog_open: false,
            prefs_file: super::prefs::default_location(),
            steps: None,
        }
    }
}

impl ExportTask {
    /// Frames done and in all (over both passes of a GIF), while an export runs.
    pub fn progress(&self) -> Option<(u32, u32)> {
        self.running.as_ref().map(|r| {
            (
                r.done.load(Ordering::Relaxed),
                r.total.load(Ordering::Relaxed),
            )
        })
    }

    /// The progress of the running export, passes and all.
    pub fn progress_detail(&self) -> Option<inbetween_export::Progress> {
        self.running.as_ref().map(|r| inbetween_export::Progress {
            done: r.done.load(Ordering::Relaxed),
            total: r.total.load(Ordering::Relaxed),
            passes: r.passes.load(Ordering::Relaxed),
        })
    }

    /// Asks the running export to stop before its next frame.
    pub fn cancel(&self) {
        if let Some(r) = &self.running {
            r.cancel.store(true, Ordering::Relaxed);
            if let Some(steps) = &self.steps {
                steps.update(|_| {});
            }
        }
    }
}

/// Starts `request` on the open document as it is now. Refused while another export runs.
pub fn start_export(world: &mut World, request: ExportRequest) {
    if world.resource::<ExportTask>().running.is_some() {
        return;
    }
    let file = crate::document::spawn::shown_file(world);
    let page = world.resource::<DocumentSettings>().page_color;
    let images = world.resource::<crate::images::ImageLibrary>().pixels();
    let mut task = world.resource_mut::<ExportTask>();
    // Checked here, so a bad range or size shows at once, not from the thread.
    let plan = match request.plan(&file) {
        Ok(plan) => plan,
        Err(e) => {
            task.outcome = Some(ExportOutcome::Failed(e.to_string()));
            return;
        }
    };
    let done = Arc::new(AtomicU32::new(0));
    let total = Arc::new(AtomicU32::new(plan.count));
    let passes = Arc::new(AtomicU32::new(1));
    let cancel = Arc::new(AtomicBool::new(false));
    let outputs = request.outputs();
    let steps = task.steps.clone();
    let thread = {
        let (done, total, cancel) = (done.clone(), total.clone(), cancel.clone());
        let passes = passes.clone();
        std::thread::spawn(move || {
            let result = request
                .run(&file, page, &images, &cancel, |p| {
                    total.store(p.total, Ordering::Relaxed);
                    passes.store(p.passes, Ordering::Relaxed);
                    done.store(p.done, Ordering::Relaxed);
                    if let Some(steps) = &steps {
                        steps.take(&cancel);
                    }
                })
                .map(|_| ())
                .map_err(|e| e.to_string());
            if let Some(steps) = &steps {
                steps.update(|s| s.stopped = true);
            }
            result
        })
    };
    task.outcome = None;
    task.running = Some(Running {
        done,
        total,
        passes,
        cancel,
        thread,
        outputs,
    });
}

/// Collects a finished export's outcome.
pub fn poll_export(mut task: ResMut<ExportTask>) {
    if !task
        .running
        .as_ref()
        .is_some_and(|r| r.thread.is_finished())
    {
        return;
    }
    let Some(running) = task.running.take() else {
        return;
    };
    let cancelled = running.cancel.load(Ordering::Relaxed);
    task.outcome = Some(match running.thread.join() {
        Ok(Ok(())) => ExportOutcome::Written(running.outputs),
        Ok(Err(_)) if cancelled => ExportOutcome::Cancelled,
        Ok(Err(e)) => ExportOutcome::Failed(e),
        Err(_) => ExportOutcome::Failed("the export stopped unexpectedly".into()),
    });
}
