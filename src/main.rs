//! `kneesim`: parse, dispatch, map errors to exit codes (0 ok, 1 failure, 2 invalid input,
//! 130 interrupted).

use clap::Parser as _;

fn main() {
    let cli = kneesim::cli::Cli::parse();
    if let Err(e) = kneesim::cli::run(cli) {
        eprintln!("error: {e:#}");
        std::process::exit(kneesim::error::exit_code(&e));
    }
}
