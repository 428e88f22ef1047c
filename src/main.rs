//! The `sylva` binary: parse the command line and run it.

use clap::Parser;

fn main() {
    let cli = sylva::cli::Cli::parse();
    if let Err(f) = sylva::cli::run(cli) {
        eprintln!("sylva: {}", f.message);
        std::process::exit(f.code);
    }
}
