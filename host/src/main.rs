//! The `auvplan` command line. Exit status: 0 done; 1 spec unsatisfiable (or no
//! plan); 2 bad input.

use std::process::ExitCode;

use auvplan::ltl;
use clap::{Parser, Subcommand, ValueEnum};

#[derive(Debug, Parser)]
#[command(name = "auvplan", version, about)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Debug, Subcommand)]
enum Command {
    /// Run the vehicle simulator: publishes navigation, takes helm set-points.
    Sim(auvplan::sim::SimArgs),
    /// Upload a compiled tables file to the vehicle (--replace re-tasks it).
    Upload(auvplan::link_host::UploadArgs),
    /// Send the vehicle to its safe behaviour.
    Abort(auvplan::link_host::AbortArgs),
    /// Compile an LTLf formula to its minimal DFA and print it.
    Dfa {
        /// The formula, in Spot's syntax (e.g. 'F a & F b').
        formula: String,
        #[arg(long, value_enum, default_value_t = DfaFormat::Text)]
        format: DfaFormat,
    },
}

#[derive(Debug, Clone, Copy, ValueEnum)]
enum DfaFormat {
    Text,
    Hoa,
    Dot,
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    match cli.command {
        Command::Dfa { formula, format } => dfa(&formula, format),
        Command::Sim(a) => auvplan::sim::main(a),
        Command::Upload(a) => auvplan::link_host::main_upload(a),
        Command::Abort(a) => auvplan::link_host::main_abort(a),
    }
}

fn dfa(formula: &str, format: DfaFormat) -> ExitCode {
    let d = match ltl::compile(formula) {
        Ok(d) => d,
        Err(e) => {
            eprintln!("error: {e}");
            return ExitCode::from(2);
        }
    };
    let out = match format {
        DfaFormat::Text => d.to_text(),
        DfaFormat::Hoa => d.to_hoa(formula),
        DfaFormat::Dot => d.to_dot(formula),
    };
    print!("{out}");
    if d.is_satisfiable() {
        ExitCode::SUCCESS
    } else {
        eprintln!("the spec is unsatisfiable: no trace is accepted");
        ExitCode::from(1)
    }
}
