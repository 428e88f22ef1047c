//! The `sylva` binary: parse the command line and run it.

use clap::Parser;
use clap::error::ErrorKind;

fn main() {
    let cli = match sylva::cli::Cli::try_parse() {
        Ok(cli) => cli,
        Err(e) if matches!(e.kind(), ErrorKind::DisplayHelp | ErrorKind::DisplayVersion) => e.exit(),
        Err(e) => {
            // One line, like every other input error; the rest of clap's text is in --help.
            let text = e.to_string();
            let first = text.lines().next().unwrap_or_default().trim_start_matches("error: ");
            eprintln!("sylva: {first} (see sylva --help)");
            std::process::exit(2);
        }
    };
    if let Err(f) = sylva::cli::run(cli) {
        eprintln!("sylva: {}", f.message);
        std::process::exit(f.code);
    }
}
