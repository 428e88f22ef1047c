//! The `sylva` binary: parse the command line and run it.

use clap::Parser;
use clap::error::ErrorKind;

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
            eprintln!("sylva: {} (see sylva --help)", line.trim_start_matches("error: "));
            std::process::exit(2);
        }
    };
    if let Err(f) = sylva::cli::run(cli) {
        eprintln!("sylva: {}", f.message);
        std::process::exit(f.code);
    }
}
