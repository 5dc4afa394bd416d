//! The `lbrmt` command line.

use clap::{Parser, Subcommand};
use std::process::ExitCode;

#[derive(Parser)]
#[command(
    name = "lbrmt",
    version,
    about = "2D fluid-structure interaction with the lattice-Boltzmann reference map technique"
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Print the version, the vector features this build uses, the cores and the kernel variants.
    Info,
    /// Run a case (not available yet: see the README's status section).
    Run {
        /// A preset name or a TOML case file.
        case: String,
    },
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    match cli.command {
        Command::Info => {
            print!("{}", lbrmt::info::report());
            ExitCode::SUCCESS
        }
        Command::Run { case } => {
            eprintln!(
                "error: `lbrmt run {case}` is not available yet: cases, solids and outputs are still being built \
                 (see the README's status section)"
            );
            ExitCode::from(2)
        }
    }
}
