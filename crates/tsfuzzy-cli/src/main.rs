//! `tsfuzzy`: the command-line front end. It only parses arguments, calls
//! the library and reports; exit codes follow the scenario format spec:
//! 0 done, 2 invalid scenario or flag, 3 the run diverged, 1 anything else.

use clap::{Parser, Subcommand};
use std::path::{Path, PathBuf};
use std::process::ExitCode;
use tsfuzzy::{RunError, Scenario, ScenarioError, Setup, Summary};

/// T-S fuzzy indirect adaptive control with actuator dead-zone
/// compensation (Chen & Yu): simulate, check and report.
#[derive(Debug, Parser)]
#[command(name = "tsfuzzy", version, about)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Debug, Subcommand)]
enum Command {
    /// Run one scenario and write trajectory.csv, summary.json and
    /// scenario.toml.
    Run {
        /// The scenario TOML file; without it, the built-in paper scenario.
        scenario: Option<PathBuf>,
        /// Output folder [default: runs/<name>/].
        #[arg(long, short)]
        out: Option<PathBuf>,
        /// Print nothing but errors.
        #[arg(long, short)]
        quiet: bool,
        /// Overwrite a finished run already in the output folder.
        #[arg(long)]
        force: bool,
        /// Also draw the figures into <out>/figures (SVG and PNG).
        #[arg(long)]
        plot: bool,
    },
    /// Draw the paper's figures (Figs. 4-14), the rule activation and the
    /// dead-zone characteristic of a run folder, as SVG and PNG.
    Plot {
        /// A run folder written by `tsfuzzy run`.
        run_dir: PathBuf,
        /// Where to write the figures [default: RUN_DIR/figures].
        #[arg(long, short)]
        out: Option<PathBuf>,
    },
    /// Run the scenario's variants side by side: adaptive, fixed-model,
    /// no-compensation, smooth-inverse, the other law, linear-feedback,
    /// feedback-linearization, dead-zone-mismatch. Writes DIR/<variant>/,
    /// DIR/compare.csv and overlay figures, and prints a markdown table.
    Compare {
        /// The scenario TOML file; without it, the built-in paper scenario.
        scenario: Option<PathBuf>,
        /// Output folder [default: runs/NAME-compare/].
        #[arg(long, short)]
        out: Option<PathBuf>,
        /// Also write DIR/report.html (table and overlays) and each
        /// variant's own report.
        #[arg(long)]
        report: bool,
        /// Overwrite finished runs already in the output folder.
        #[arg(long)]
        force: bool,
    },
    /// Run a parameter grid or Monte Carlo sweep over a base scenario in
    /// parallel: one sweep.csv row per run. `tsfuzzy sweep merge DIR...`
    /// merges shards.
    #[command(args_conflicts_with_subcommands = true)]
    Sweep {
        #[command(subcommand)]
        merge: Option<SweepCommand>,
        /// The sweep TOML file.
        file: Option<PathBuf>,
        /// Output folder [default: runs/STEM-sweep/].
        #[arg(long, short)]
        out: Option<PathBuf>,
        /// Run only the runs with index mod N = K (e.g. 0/4 ... 3/4).
        #[arg(long, value_name = "K/N")]
        shard: Option<String>,
        /// Continue a sweep already in the output folder.
        #[arg(long)]
        resume: bool,
        /// Replace a sweep already in the output folder.
        #[arg(long)]
        force: bool,
        /// Worker threads [default: all cores].
        #[arg(long)]
        threads: Option<usize>,
        /// No progress bar or summary.
        #[arg(long, short)]
        quiet: bool,
    },
    /// Write RUN_DIR/report.html: scenario, design check, metrics and every
    /// figure in one self-contained file.
    Report {
        /// A run folder written by `tsfuzzy run`.
        run_dir: PathBuf,
    },
    /// Validate a scenario without running it and report the design: each
    /// check, the eigenvalues of A_s, P, p1, the rules and their local
    /// models, rho, effective gains and warnings. Exit 0 valid, 2 invalid.
    Check {
        /// The scenario TOML file; without it, the built-in paper scenario.
        scenario: Option<PathBuf>,
        /// Output format.
        #[arg(long, value_enum, default_value_t = Format::Text)]
        format: Format,
    },
    /// Write the scenario's controller (design solved here, in f64) as
    /// source for the target: Rust constants for a no_std crate, or a C
    /// header for the C API. Exit 0 written, 2 invalid scenario or flag or
    /// a feature the target lacks, 1 the output cannot be written.
    Export {
        /// The scenario TOML file; without it, the built-in paper scenario.
        scenario: Option<PathBuf>,
        /// Target language.
        #[arg(long, value_enum)]
        lang: Lang,
        /// Output file [default: standard output]; written through a
        /// temporary name, so a failed export leaves an old file alone.
        #[arg(long, short)]
        out: Option<PathBuf>,
        /// C only: prefix of every name [default: from the scenario name].
        #[arg(long)]
        prefix: Option<String>,
    },
}

/// Languages of `tsfuzzy export`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
enum Lang {
    /// `pub const` items for a no_std Rust crate.
    Rust,
    /// A header of `static const` arrays and a `TsfuzzyConfig` for the C API.
    C,
}

#[derive(Debug, Subcommand)]
enum SweepCommand {
    /// Merge the sweep.csv of shard folders into one, in run order; fails
    /// on missing or duplicated runs.
    Merge {
        /// The shard folders.
        #[arg(required = true)]
        dirs: Vec<PathBuf>,
        /// Output folder for the merged sweep.csv.
        #[arg(long, short, default_value = "sweep-merged")]
        out: PathBuf,
    },
}

/// Report formats.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
enum Format {
    /// Human-readable text.
    Text,
    /// One JSON object, for scripts.
    Json,
}

/// Exit code 2: the scenario or a flag is invalid.
const EXIT_INVALID: u8 = 2;
/// Exit code 3: the run diverged.
const EXIT_DIVERGED: u8 = 3;

fn load(path: Option<&Path>) -> Result<Scenario, ScenarioError> {
    match path {
        Some(p) => Scenario::from_path(p),
        None => Ok(Scenario::paper()),
    }
}

/// A folder name from a scenario name: letters, digits, `.`, `-`, `_` kept.
fn folder_name(name: &str) -> String {
    let s: String = name
        .chars()
        .map(|c| {
            if c.is_ascii_alphanumeric() || "-_.".contains(c) {
                c
            } else {
                '-'
            }
        })
        .collect();
    let s = s.trim_matches('.').to_string();
    if s.is_empty() {
        "run".into()
    } else {
        s
    }
}

fn print_summary(s: &Summary, dir: &Path) {
    let settle = s
        .settling_time_z1
        .map_or("never".to_string(), |t| format!("{t:.3} s"));
    println!(
        "{}: {} steps, {} rows recorded, {:.3} s wall time",
        s.name, s.steps, s.rows, s.wall_time_s
    );
    if s.diverged {
        println!(
            "  DIVERGED at t = {} s ({} left the allowed range)",
            s.diverged_at.unwrap_or(f64::NAN),
            s.diverged_component.as_deref().unwrap_or("?")
        );
    }
    println!(
        "  final |z| = {:.3e}   max |u| = {:.4}   settling time of z1 (2%) = {}",
        s.final_z_norm, s.max_abs_u, settle
    );
    println!("  wrote {}", dir.display());
}

/// A progress bar on stderr, shown only when stderr is a terminal, not
/// `--quiet`, and the run has taken longer than a second.
fn progress_bar(quiet: bool) -> impl FnMut(u64, u64) {
    use std::io::IsTerminal;
    let enabled = !quiet && std::io::stderr().is_terminal();
    let start = std::time::Instant::now();
    let mut bar: Option<indicatif::ProgressBar> = None;
    move |k, n| {
        if !enabled {
            return;
        }
        if bar.is_none() && start.elapsed().as_secs_f64() > 1.0 && k < n {
            let b = indicatif::ProgressBar::new(n).with_elapsed(start.elapsed());
            if let Ok(style) = indicatif::ProgressStyle::with_template(
                "{bar:40} {pos}/{len} steps  {elapsed_precise} elapsed, ETA {eta_precise}",
            ) {
                b.set_style(style);
            }
            bar = Some(b);
        }
        if let Some(b) = &bar {
            b.set_position(k);
            if k >= n {
                b.finish_and_clear();
            }
        }
    }
}

fn run_cmd(
    scenario: Option<&Path>,
    out: Option<&Path>,
    quiet: bool,
    force: bool,
    plot: bool,
) -> Result<ExitCode, RunError> {
    let sc = load(scenario)?;
    let setup = Setup::new(&sc)?;
    let dir = out
        .map(Path::to_path_buf)
        .unwrap_or_else(|| Path::new("runs").join(folder_name(&sc.name)));
    if !force && tsfuzzy::output::holds_finished_run(&dir) {
        eprintln!(
            "error: {} already holds a finished run (summary.json); pass --force to overwrite it or --out to write elsewhere",
            dir.display()
        );
        return Ok(ExitCode::from(EXIT_INVALID));
    }
    let summary = tsfuzzy::run_to_dir_with_progress(&setup, &dir, &mut progress_bar(quiet))?;
    if !quiet {
        print_summary(&summary, &dir);
    }
    if plot {
        let figs = dir.join("figures");
        match tsfuzzy::plot_run(&dir, &figs) {
            Ok(files) if !quiet => {
                println!("  drew {} figures into {}", files.len() / 2, figs.display())
            }
            Ok(_) => {}
            Err(e) => {
                eprintln!("error: plotting failed: {e}");
                // the run itself is written; a diverged one still says so
                return Ok(if summary.diverged {
                    ExitCode::from(EXIT_DIVERGED)
                } else {
                    ExitCode::FAILURE
                });
            }
        }
    }
    Ok(if summary.diverged {
        ExitCode::from(EXIT_DIVERGED)
    } else {
        ExitCode::SUCCESS
    })
}

fn compare_cmd(
    scenario: Option<&Path>,
    out: Option<&Path>,
    report: bool,
    force: bool,
) -> Result<ExitCode, RunError> {
    let sc = load(scenario)?;
    Setup::new(&sc)?;
    if sc.controller.kind != tsfuzzy::scenario::ControllerKind::AdaptiveFuzzy {
        eprintln!(
            "error: controller.kind: compare sets the adaptive-fuzzy scheme against the other designs; the scenario must use kind = \"adaptive-fuzzy\" (the default)"
        );
        return Ok(ExitCode::from(EXIT_INVALID));
    }
    let dir = out
        .map(Path::to_path_buf)
        .unwrap_or_else(|| Path::new("runs").join(format!("{}-compare", folder_name(&sc.name))));
    let taken: Vec<String> = tsfuzzy::compare::variants(&sc)
        .into_iter()
        .map(|(v, _)| v)
        .filter(|v| tsfuzzy::output::holds_finished_run(&dir.join(v)))
        .collect();
    if !force && !taken.is_empty() {
        eprintln!(
            "error: {} already holds finished runs ({}); pass --force to overwrite them or --out to write elsewhere",
            dir.display(),
            taken.join(", ")
        );
        return Ok(ExitCode::from(EXIT_INVALID));
    }
    let rows = tsfuzzy::compare::run_compare(&sc, &dir)?;
    print!("{}", tsfuzzy::compare::markdown_table(&rows));
    let overlays = tsfuzzy::compare::overlay_figures(&dir, &rows);
    let fail = |e: &dyn std::fmt::Display| {
        eprintln!("error: {e}");
        ExitCode::FAILURE
    };
    for fig in &overlays {
        if let Err(e) = tsfuzzy::plot::save(fig, &dir, tsfuzzy::plot::SIZE) {
            return Ok(fail(&e));
        }
    }
    if report {
        for r in &rows {
            if let Err(e) = tsfuzzy::report_run(&dir.join(&r.variant)) {
                return Ok(fail(&e));
            }
        }
        match tsfuzzy::report::compare_html(&sc.name, &rows, &overlays) {
            Ok(html) => {
                let path = dir.join("report.html");
                if let Err(e) = std::fs::write(&path, html) {
                    return Ok(fail(&e));
                }
                println!("wrote {}", path.display());
            }
            Err(e) => return Ok(fail(&e)),
        }
    }
    println!(
        "wrote {} (compare.csv, compare-z1 and compare-u figures, one folder per variant)",
        dir.display()
    );
    Ok(ExitCode::SUCCESS)
}

fn parse_shard(s: &str) -> Option<(u64, u64)> {
    let (k, n) = s.split_once('/')?;
    let (k, n) = (k.trim().parse().ok()?, n.trim().parse().ok()?);
    (n >= 1 && k < n).then_some((k, n))
}

#[allow(clippy::too_many_arguments)]
fn sweep_cmd(
    file: &Path,
    out: Option<&Path>,
    shard: Option<&str>,
    resume: bool,
    force: bool,
    threads: Option<usize>,
    quiet: bool,
) -> Result<ExitCode, RunError> {
    let shard = match shard {
        None => (0, 1),
        Some(s) => match parse_shard(s) {
            Some(p) => p,
            None => {
                eprintln!("error: --shard: expected K/N with 0 <= K < N, got `{s}`");
                return Ok(ExitCode::from(EXIT_INVALID));
            }
        },
    };
    if threads == Some(0) {
        eprintln!("error: --threads: must be at least 1");
        return Ok(ExitCode::from(EXIT_INVALID));
    }
    let sweep = tsfuzzy::sweep::Sweep::load(file)?;
    let stem = file
        .file_stem()
        .map_or("sweep".into(), |s| s.to_string_lossy().to_string());
    let dir = out
        .map(Path::to_path_buf)
        .unwrap_or_else(|| Path::new("runs").join(format!("{}-sweep", folder_name(&stem))));
    if !resume && !force && dir.join("sweep.csv").exists() {
        eprintln!(
            "error: {} already holds a sweep; pass --resume to continue it, --force to replace it, or --out to write elsewhere",
            dir.display()
        );
        return Ok(ExitCode::from(EXIT_INVALID));
    }
    use std::io::IsTerminal;
    let bar = (!quiet && std::io::stderr().is_terminal()).then(|| {
        let b = indicatif::ProgressBar::new(0);
        if let Ok(style) = indicatif::ProgressStyle::with_template(
            "{bar:40} {pos}/{len} runs  {elapsed_precise} elapsed, ETA {eta_precise}",
        ) {
            b.set_style(style);
        }
        b
    });
    let start = std::time::Instant::now();
    let opts = tsfuzzy::sweep::SweepOptions {
        shard,
        resume,
        force,
        threads,
        ..Default::default()
    };
    let outcome = tsfuzzy::sweep::run_sweep(&sweep, &dir, opts, &|done, total| {
        if let Some(b) = &bar {
            b.set_length(total);
            b.set_position(done);
        }
    })?;
    if let Some(b) = &bar {
        b.finish_and_clear();
    }
    let mut drew = 0;
    if shard.1 == 1 {
        match tsfuzzy::sweep::draw_plots(&dir) {
            Ok(files) => drew = files.len() / 2,
            Err(e) => eprintln!("warning: could not draw the sweep's pictures: {e}"),
        }
    }
    if !quiet {
        println!(
            "{} runs in this shard ({} run now, {} invalid, {} diverged) in {:.2} s; wrote {}/sweep.csv{}",
            outcome.shard_runs,
            outcome.ran,
            outcome.invalid,
            outcome.diverged,
            start.elapsed().as_secs_f64(),
            dir.display(),
            if drew > 0 { format!(" and {drew} pictures") } else { String::new() }
        );
    }
    Ok(ExitCode::SUCCESS)
}

fn check_cmd(scenario: Option<&Path>, format: Format) -> ExitCode {
    let report = match load(scenario) {
        Ok(sc) => tsfuzzy::check::Report::new(&sc),
        Err(e @ ScenarioError::Read { .. }) => {
            eprintln!("error: {e}");
            return ExitCode::FAILURE;
        }
        Err(e) => tsfuzzy::check::Report::unparsed(e),
    };
    match format {
        Format::Text => print!("{report}"),
        Format::Json => match serde_json::to_string_pretty(&report) {
            Ok(j) => println!("{j}"),
            Err(e) => {
                eprintln!("error: {e}");
                return ExitCode::FAILURE;
            }
        },
    }
    if report.valid {
        ExitCode::SUCCESS
    } else {
        ExitCode::from(EXIT_INVALID)
    }
}

fn export_cmd(
    scenario: Option<&Path>,
    lang: Lang,
    out: Option<&Path>,
    prefix: Option<&str>,
) -> ExitCode {
    let setup = match load(scenario).and_then(|sc| Setup::new(&sc)) {
        Ok(s) => s,
        Err(e) => return report(&RunError::Scenario(e)),
    };
    if prefix.is_some() && lang != Lang::C {
        eprintln!("error: --prefix: only used with --lang c");
        return ExitCode::from(EXIT_INVALID);
    }
    let text = match lang {
        Lang::Rust => tsfuzzy::export::rust_module(&setup),
        Lang::C => {
            let prefix = prefix.map_or_else(
                || tsfuzzy::export::c_prefix(&setup.scenario.name),
                String::from,
            );
            if prefix.is_empty()
                || !prefix
                    .chars()
                    .all(|c| c.is_ascii_alphanumeric() || c == '_')
                || prefix.starts_with(|c: char| c.is_ascii_digit())
            {
                eprintln!("error: --prefix: `{prefix}` is not a C identifier (letters, digits, _; not starting with a digit)");
                return ExitCode::from(EXIT_INVALID);
            }
            tsfuzzy::export::c_header(&setup, &prefix)
        }
    };
    let text = match text {
        Ok(t) => t,
        Err(e) => {
            eprintln!("error: {e}");
            return ExitCode::from(EXIT_INVALID);
        }
    };
    let Some(out) = out else {
        print!("{text}");
        return ExitCode::SUCCESS;
    };
    // a temporary name of our own next to the output, renamed into place
    let mut tmp_name = out.file_name().unwrap_or_default().to_os_string();
    tmp_name.push(format!(".{}.tsfuzzy-tmp", std::process::id()));
    let tmp = out.with_file_name(tmp_name);
    match std::fs::write(&tmp, &text).and_then(|()| std::fs::rename(&tmp, out)) {
        Ok(()) => {
            eprintln!("wrote {}", out.display());
            ExitCode::SUCCESS
        }
        Err(e) => {
            let _ = std::fs::remove_file(&tmp);
            eprintln!("error: writing {}: {e}", out.display());
            ExitCode::FAILURE
        }
    }
}

fn report(e: &RunError) -> ExitCode {
    eprintln!("error: {e}");
    match e {
        RunError::Scenario(ScenarioError::Parse { .. } | ScenarioError::Invalid { .. }) => {
            ExitCode::from(EXIT_INVALID)
        }
        _ => ExitCode::FAILURE,
    }
}

fn main() -> ExitCode {
    let cli = match Cli::try_parse() {
        Ok(c) => c,
        Err(e) => {
            let _ = e.print();
            return match e.kind() {
                clap::error::ErrorKind::DisplayHelp | clap::error::ErrorKind::DisplayVersion => {
                    ExitCode::SUCCESS
                }
                _ => ExitCode::from(EXIT_INVALID),
            };
        }
    };
    match cli.command {
        Command::Run {
            scenario,
            out,
            quiet,
            force,
            plot,
        } => run_cmd(scenario.as_deref(), out.as_deref(), quiet, force, plot)
            .unwrap_or_else(|e| report(&e)),
        Command::Check { scenario, format } => check_cmd(scenario.as_deref(), format),
        Command::Export {
            scenario,
            lang,
            out,
            prefix,
        } => export_cmd(scenario.as_deref(), lang, out.as_deref(), prefix.as_deref()),
        Command::Plot { run_dir, out } => {
            let out = out.unwrap_or_else(|| run_dir.join("figures"));
            match tsfuzzy::plot_run(&run_dir, &out) {
                Ok(files) => {
                    println!("drew {} figures into {}", files.len() / 2, out.display());
                    ExitCode::SUCCESS
                }
                Err(e) => {
                    eprintln!("error: {e}");
                    ExitCode::FAILURE
                }
            }
        }
        Command::Compare {
            scenario,
            out,
            report: with_report,
            force,
        } => compare_cmd(scenario.as_deref(), out.as_deref(), with_report, force)
            .unwrap_or_else(|e| report(&e)),
        Command::Sweep {
            merge: Some(SweepCommand::Merge { dirs, out }),
            ..
        } => match tsfuzzy::sweep::merge(&dirs, &out) {
            Ok(rows) => {
                let drew = tsfuzzy::sweep::draw_plots(&out).map_or(0, |f| f.len() / 2);
                println!(
                    "merged {rows} runs into {}/sweep.csv ({drew} pictures)",
                    out.display()
                );
                ExitCode::SUCCESS
            }
            Err(e) => {
                eprintln!("error: {e}");
                ExitCode::FAILURE
            }
        },
        Command::Sweep {
            merge: None,
            file,
            out,
            shard,
            resume,
            force,
            threads,
            quiet,
        } => match file {
            None => {
                eprintln!("error: give a sweep file (tsfuzzy sweep SWEEP.toml) or `tsfuzzy sweep merge DIR...`");
                ExitCode::from(EXIT_INVALID)
            }
            Some(f) => sweep_cmd(
                &f,
                out.as_deref(),
                shard.as_deref(),
                resume,
                force,
                threads,
                quiet,
            )
            .unwrap_or_else(|e| report(&e)),
        },
        Command::Report { run_dir } => match tsfuzzy::report_run(&run_dir) {
            Ok(path) => {
                println!("wrote {}", path.display());
                ExitCode::SUCCESS
            }
            Err(e) => {
                eprintln!("error: {e}");
                ExitCode::FAILURE
            }
        },
    }
}
