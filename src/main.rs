//! The `sylva` binary: parse the command line and run it.

use clap::error::ErrorKind;
use clap::{CommandFactory, Parser};

/// Counts heap bytes so `sylva tradeoff` can report the peak memory of growth.
#[global_allocator]
static ALLOCATOR: sylva::model::heap::CountingAlloc = sylva::model::heap::CountingAlloc;

fn main() {
    let cli = match sylva::cli::Cli::try_parse() {
        Ok(cli) => cli,
        Err(e) if matches!(e.kind(), ErrorKind::DisplayHelp | ErrorKind::DisplayVersion) => e.exit(),
        Err(e) => {
            // One line, like every other input error: clap's message with the lines that name
            // the arguments folded in; its usage and tips are in --help.
            let text = e.to_string();
            let message: Vec<&str> = text
                .lines()
                .map(str::trim)
                .take_while(|l| !l.starts_with("Usage:") && !l.starts_with("tip:") && !l.starts_with("For more"))
                .filter(|l| !l.is_empty())
                .collect();
            let line = message.join(" ");
            // Point at the subcommand's own help when one was named.
            let sub = std::env::args()
                .nth(1)
                .filter(|a| sylva::cli::Cli::command().find_subcommand(a).is_some())
                .map(|a| format!("{a} "))
                .unwrap_or_default();
            eprintln!("sylva: {} (see sylva {sub}--help)", line.trim_start_matches("error: "));
            std::process::exit(2);
        }
    };
    #[cfg(all(unix, feature = "render"))]
    if !matches!(
        cli.command,
        Some(
            sylva::cli::Command::Grow(_)
                | sylva::cli::Command::Check(_)
                | sylva::cli::Command::Batch(_)
                | sylva::cli::Command::Bench(_)
                | sylva::cli::Command::Sky(_)
        )
    ) {
        private_runtime_dir();
    }
    if let Err(f) = sylva::cli::run(cli) {
        eprintln!("sylva: {}", f.message);
        std::process::exit(f.code);
    }
}

/// Mesa's Vulkan drivers load libwayland-client, which prints "error: XDG_RUNTIME_DIR is invalid or
/// not set in the environment" at every device start where the variable is unset (headless
/// servers, CI, cron). Point it at a private folder of our own so a successful render prints
/// nothing on stderr; a variable that is set is left alone.
#[cfg(all(unix, feature = "render"))]
#[allow(unsafe_code)] // `set_var` is unsafe once threads exist; see the SAFETY note below.
fn private_runtime_dir() {
    use std::os::unix::fs::{DirBuilderExt, MetadataExt, PermissionsExt};
    if std::env::var_os("XDG_RUNTIME_DIR").is_some() {
        return;
    }
    let Ok(me) = std::fs::metadata("/proc/self").map(|m| m.uid()) else {
        return;
    };
    let dir = std::env::temp_dir().join(format!("sylva-runtime-{me}"));
    let _ = std::fs::DirBuilder::new().mode(0o700).create(&dir);
    // Only a folder that is ours and private (someone else's would be a trap).
    let ok = std::fs::symlink_metadata(&dir)
        .is_ok_and(|m| m.is_dir() && m.uid() == me && m.permissions().mode() & 0o077 == 0);
    if ok {
        // SAFETY: called from main before any other thread exists (no reader can race the write).
        unsafe { std::env::set_var("XDG_RUNTIME_DIR", &dir) };
    }
}
