//! The command line: `sylva grow`, `sylva batch`, `sylva check`, `sylva bench`,
//! `sylva sky`, (with the `render` feature) `sylva render` and (with `gui`) `sylva edit`, which is
//! also what `sylva` alone runs. Each command is a plain struct
//! parsed once; errors carry an exit code (2 for bad input) and a one-line message.

pub(crate) mod batch;
pub(crate) mod bench;
pub(crate) mod check;
#[cfg(feature = "gui")]
pub(crate) mod edit;
pub(crate) mod export;
pub(crate) mod grow;
mod grow_scene;
mod preset_input;
#[cfg(feature = "render")]
pub(crate) mod render;
#[cfg(feature = "render")]
mod render_scene;
pub(crate) mod sky;
#[cfg(feature = "render")]
pub(crate) mod tradeoff;

use clap::{Parser, Subcommand};

/// Sylva: procedural plants from a self-organising growth engine.
#[derive(Debug, Parser)]
#[command(name = "sylva", version, about)]
pub struct Cli {
    /// What to do (none: open the editor, in builds with the editor).
    #[command(subcommand)]
    pub command: Option<Command>,
}

/// The subcommands.
#[derive(Debug, Subcommand)]
pub enum Command {
    /// Grow a plant from a preset and print a summary.
    Grow(grow::GrowArgs),
    /// Validate presets and report every problem.
    Check(check::CheckArgs),
    /// Grow, mesh and export every preset × seed in parallel.
    Batch(batch::BatchArgs),
    /// Measure growth speed and memory for both environments.
    Bench(bench::BenchArgs),
    /// Print the Preetham sky's colour in one view direction.
    Sky(sky::SkyArgs),
    /// Grow, mesh and render a plant offscreen to PNG (Preetham sky, sun shadows, translucent leaves).
    #[cfg(feature = "render")]
    Render(render::RenderArgs),
    /// Sweep every knob that trades speed for accuracy and write a report with plots.
    #[cfg(feature = "render")]
    Tradeoff(tradeoff::TradeoffArgs),
    /// Open the editor: live regrowth, painting growth volumes, presets, export.
    #[cfg(feature = "gui")]
    Edit(edit::EditArgs),
}

/// A failed command: exit code and a one-line message.
#[derive(Debug)]
pub struct Failure {
    /// Process exit code: 2 for bad input, 1 for anything else.
    pub code: i32,
    /// What went wrong and where.
    pub message: String,
}

impl Failure {
    /// Bad input (exit code 2).
    pub fn input(message: impl std::fmt::Display) -> Self {
        Self {
            code: 2,
            message: message.to_string(),
        }
    }

    /// Any other failure (exit code 1).
    pub fn other(message: impl std::fmt::Display) -> Self {
        Self {
            code: 1,
            message: message.to_string(),
        }
    }
}

/// Runs a parsed command line.
pub fn run(cli: Cli) -> Result<(), Failure> {
    let Some(command) = cli.command else {
        #[cfg(feature = "gui")]
        return edit::run(&edit::EditArgs::default());
        #[cfg(not(feature = "gui"))]
        return Err(Failure::input(
            "no command given and this build has no editor (feature `gui`): see sylva --help",
        ));
    };
    match command {
        Command::Grow(a) => grow::run(&a),
        Command::Check(a) => check::run(&a),
        Command::Batch(a) => batch::run(&a),
        Command::Bench(a) => bench::run(&a),
        Command::Sky(a) => sky::run(&a),
        #[cfg(feature = "render")]
        Command::Render(a) if a.scene.is_some() => render_scene::run(&a),
        #[cfg(feature = "render")]
        Command::Render(a) => render::run(&a),
        #[cfg(feature = "render")]
        Command::Tradeoff(a) => tradeoff::run(&a),
        #[cfg(feature = "gui")]
        Command::Edit(a) => edit::run(&a),
    }
}

#[cfg(feature = "render")]
/// A renderer error with its exit code: 2 for sizes and sky settings the user chose, 1 otherwise.
pub fn render_failure(e: crate::render::RenderError) -> Failure {
    match e {
        crate::render::RenderError::Size { .. } | crate::render::RenderError::Sky(_) => Failure::input(e),
        _ => Failure::other(e),
    }
}

/// `Ok` when `value` lies in `lo..=hi`, else a bad-input failure naming the flag and the range.
pub fn check_range(flag: &str, value: f64, lo: f64, hi: f64) -> Result<(), Failure> {
    if !(value >= lo && value <= hi) {
        return Err(Failure::input(format!("{flag} = {value}: expected {lo} to {hi}")));
    }
    Ok(())
}

/// `Ok` for a finite angle (any turn), else a bad-input failure naming the flag.
pub fn check_finite(flag: &str, value: f64) -> Result<(), Failure> {
    if !value.is_finite() {
        return Err(Failure::input(format!("{flag} = {value}: expected a finite angle")));
    }
    Ok(())
}
