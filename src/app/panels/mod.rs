//! The editor's side panels, one per file: the preset's parameters (built from the option
//! schema), sky and light, view, and stats.

mod parameters;
mod sky;
mod stats;
mod view;

pub(crate) use parameters::parameters;
pub(crate) use stats::stats;
pub(crate) use view::view_panel;
