//! `tsfuzzy`: the command-line front end. `main` parses the arguments and
//! dispatches to one file per command (`commands/`); `exit` is the one map
//! from outcomes to exit codes: 0 done, 2 invalid scenario or flag, 3 the
//! run diverged, 1 anything else (`docs/format.md`).
// `println!` and `eprintln!` panic when their stream cannot be written:
// `out!` and `errln!` instead
#![deny(clippy::print_stdout, clippy::print_stderr)]

/// `print!` to stdout that ends the program quietly when stdout is closed
/// (`tsfuzzy check | head`), instead of panicking on the broken pipe.
#[macro_export]
macro_rules! out {
    ($($arg:tt)*) => {
        $crate::write_stdout(format_args!($($arg)*))
    };
}

/// `println!` with the behaviour of [`out!`].
#[macro_export]
macro_rules! outln {
    () => {
        $crate::out!("\n")
    };
    ($($arg:tt)*) => {
        $crate::write_stdout(format_args!("{}\n", format_args!($($arg)*)))
    };
}

/// `eprintln!` that never panics: a standard error that cannot be written
/// (`2>/dev/full`, a closed pipe) loses the message, not the command (and
/// not its exit code).
#[macro_export]
macro_rules! errln {
    ($($arg:tt)*) => {{
        use std::io::Write as _;
        let _ = writeln!(std::io::stderr(), $($arg)*);
    }};
}

/// Writes to stdout; a reader that went away ends the program with exit 0
/// (it asked for no more), any other write error with exit 1.
pub fn write_stdout(args: std::fmt::Arguments<'_>) {
    use std::io::Write;
    if let Err(e) = std::io::stdout().lock().write_fmt(args) {
        if e.kind() == std::io::ErrorKind::BrokenPipe {
            std::process::exit(0);
        }
        crate::errln!("error: writing to standard output: {e}");
        std::process::exit(1);
    }
}

mod args;
mod commands;
mod exit;
mod progress;

use args::{Cli, Command, SweepCommand};
use clap::Parser;
use std::process::ExitCode;

fn main() -> ExitCode {
    let cli = match Cli::try_parse() {
        Ok(c) => c,
        Err(e) => {
            let _ = e.print();
            return match e.kind() {
                clap::error::ErrorKind::DisplayHelp | clap::error::ErrorKind::DisplayVersion => {
                    ExitCode::SUCCESS
                }
                _ => ExitCode::from(exit::EXIT_INVALID),
            };
        }
    };
    exit::exit_code(dispatch(cli.command))
}

fn dispatch(command: Command) -> Result<exit::Done, exit::Failure> {
    match command {
        Command::Run {
            scenario,
            out,
            quiet,
            force,
            plot,
        } => commands::run::run(commands::run::RunArgs {
            scenario: scenario.as_deref(),
            out: out.as_deref(),
            quiet,
            force,
            plot,
        }),
        Command::Model { command } => commands::model::run(command),
        Command::Check { scenario, format } => commands::check::run(scenario.as_deref(), format),
        Command::Export {
            scenario,
            lang,
            out,
            prefix,
            force,
        } => commands::export::run(
            scenario.as_deref(),
            lang,
            out.as_deref(),
            prefix.as_deref(),
            force,
        ),
        Command::Plot {
            run_dir,
            out,
            from,
            to,
            log,
        } => commands::plot::run(
            &run_dir,
            out.as_deref(),
            tsfuzzy_lab::plot::View { from, to, log },
        ),
        Command::Compare {
            scenario,
            out,
            report,
            force,
        } => commands::compare::run(scenario.as_deref(), out.as_deref(), report, force),
        Command::Sweep {
            merge: Some(SweepCommand::Merge { dirs, out, force }),
            ..
        } => commands::sweep::merge(&dirs, &out, force),
        Command::Sweep {
            merge: None,
            file,
            out,
            shard,
            resume,
            force,
            threads,
            quiet,
        } => commands::sweep::run(commands::sweep::SweepArgs {
            file: file.as_deref(),
            out: out.as_deref(),
            shard: shard.as_deref(),
            resume,
            force,
            threads,
            quiet,
        }),
        Command::Report { run_dir } => commands::report::run(&run_dir),
    }
}
