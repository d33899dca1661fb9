//! The inspector's IK chain section: the chains the selected shape is part of (solver, tolerance,
//! iteration cap, pinned root, remove), and a button that makes a chain from the selection (the
//! effector first, then the target). Edits are `SetIkChains` commands over the whole list of the
//! document's chains, as the file's records.

use bevy_egui::egui;
use inbetween_scene::schema::{IkRecord, SolverRecord};

use crate::chains::MAX_ITERATIONS;

/// What the section shows, filled from the world by `sync_rig_inspector`.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct ChainsInfo {
    /// Every chain of the document.
    pub all: Vec<IkRecord>,
    /// Indices into `all` of the chains the single selected shape is part of (root, effector or
    /// target).
    pub shown: Vec<usize>,
    /// The chain the selection would make (two shapes selected, the first hanging from a parent),
    /// with the effector's and target's names.
    pub proposal: Option<(IkRecord, String, String)>,
    /// Shape names by id, for the chains shown.
    pub names: Vec<(u64, String)>,
}

impl ChainsInfo {
    fn name(&self, id: u64) -> &str {
        self.names
            .iter()
            .find(|(i, _)| *i == id)
            .map_or("?", |(_, n)| n.as_str())
    }
}

const SOLVERS: [(SolverRecord, &str); 3] = [
    (SolverRecord::Fabrik, "FABRIK"),
    (SolverRecord::JacobianTranspose, "Jacobian transpose"),
    (SolverRecord::DampedLeastSquares, "Damped least squares"),
];

/// What the user did in the section.
#[derive(Clone, Debug, PartialEq)]
pub enum ChainEdit {
    /// The chain list as edited (a field changed); previewed, recorded when the edit ends.
    Edit(Vec<IkRecord>),
    /// A new list to record at once (a chain added or removed).
    Commit(Vec<IkRecord>),
}

/// Draws the section; returns the edit, if any.
pub fn chain_section(ui: &mut egui::Ui, info: &ChainsInfo) -> Option<ChainEdit> {
    let mut out = None;
    if let Some((record, effector, target)) = &info.proposal {
        let button = ui
            .button(format!("Make IK chain: {effector} reaches for {target}"))
            .on_hover_text("The first selected shape becomes the end effector of a chain from its top-level parent; the second is the target it reaches for");
        if button.clicked() {
            let mut all = info.all.clone();
            all.retain(|c| c.effector != record.effector || c.root != record.root);
            all.push(*record);
            out = Some(ChainEdit::Commit(all));
        }
    }
    for &i in &info.shown {
        let Some(chain) = info.all.get(i) else {
            continue;
        };
        let mut edited = *chain;
        ui.separator();
        ui.label(format!(
            "IK chain: {} to {}, reaching for {}",
            info.name(chain.root),
            info.name(chain.effector),
            info.name(chain.target)
        ));
        let name = SOLVERS
            .iter()
            .find(|(s, _)| *s == chain.solver)
            .map_or("FABRIK", |(_, n)| *n);
        egui::ComboBox::from_id_salt(("chain_solver", i))
            .selected_text(name)
            .show_ui(ui, |ui| {
                for (solver, label) in SOLVERS {
                    ui.selectable_value(&mut edited.solver, solver, label);
                }
            });
        ui.horizontal(|ui| {
            ui.label("Tolerance");
            let mut t = f64::from(edited.tolerance);
            if ui
                .add(
                    egui::DragValue::new(&mut t)
                        .speed(0.01)
                        .range(1e-4..=100.0)
                        .update_while_editing(false),
                )
                .changed()
                && t.is_finite()
                && t > 0.0
            {
                edited.tolerance = t as f32;
            }
            ui.label("Iterations");
            let mut n = edited.max_iterations;
            if ui
                .add(
                    egui::DragValue::new(&mut n)
                        .range(1..=MAX_ITERATIONS)
                        .update_while_editing(false),
                )
                .changed()
            {
                edited.max_iterations = n.clamp(1, MAX_ITERATIONS);
            }
        });
        ui.checkbox(&mut edited.pinned_root, "Pin root");
        if edited != *chain {
            let mut all = info.all.clone();
            all[i] = edited;
            out = Some(ChainEdit::Edit(all));
        }
        if ui.button("Remove IK chain").clicked() {
            let mut all = info.all.clone();
            all.remove(i);
            out = Some(ChainEdit::Commit(all));
        }
    }
    out
}
