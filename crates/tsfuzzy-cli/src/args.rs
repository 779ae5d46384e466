//! The command line: every command, flag and value, as clap types.

use clap::{Parser, Subcommand};
use std::path::PathBuf;

/// T-S fuzzy indirect adaptive control with actuator dead-zone
/// compensation (Chen & Yu): simulate, check and report.
#[derive(Debug, Parser)]
#[command(name = "tsfuzzy", version, about)]
pub struct Cli {
    #[command(subcommand)]
    pub command: Command,
}

#[derive(Debug, Subcommand)]
pub enum Command {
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
    /// Draw the paper's figures (Figs. 2-14: the memberships and the time
    /// plots), the rule activation, the model-error maps and the dead-zone
    /// characteristic of a run folder, as SVG and PNG.
    Plot {
        /// A run folder written by `tsfuzzy run`.
        run_dir: PathBuf,
        /// Where to write the figures [default: RUN_DIR/figures].
        #[arg(long, short)]
        out: Option<PathBuf>,
        /// Draw the time plots from this time on, s.
        #[arg(long, value_name = "T")]
        from: Option<f64>,
        /// Draw the time plots up to this time, s.
        #[arg(long, value_name = "T")]
        to: Option<f64>,
        /// Draw log10 |y| instead of y.
        #[arg(long)]
        log: bool,
    },
    /// Run the scenario's variants side by side: adaptive, fixed-model,
    /// no-compensation, smooth-inverse, the other law, linear-feedback,
    /// feedback-linearization, dead-zone-mismatch, sigma-modification,
    /// affine consequents. Writes DIR/<variant>/,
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
        /// Worker threads, 1 to 1024 [default: all cores].
        #[arg(long)]
        threads: Option<usize>,
        /// No progress bar or summary.
        #[arg(long, short)]
        quiet: bool,
    },
    /// T-S models in and out: export as MATLAB .fis or fuzzylite .fll,
    /// import one into a scenario, identify the consequents from data.
    Model {
        #[command(subcommand)]
        command: ModelCommand,
    },
    /// Write RUN_DIR/report.html: scenario, design check, metrics and every
    /// figure in one self-contained file.
    Report {
        /// A run folder written by `tsfuzzy run`.
        run_dir: PathBuf,
    },
    /// Validate a scenario without running it and report the design: each
    /// check, the eigenvalues of A_s, P, p1, the rules and their local
    /// models, rho, effective gains and warnings. Exit 0 valid, 2 invalid,
    /// 1 the file cannot be read.
    Check {
        /// The scenario TOML file; without it, the built-in paper scenario.
        scenario: Option<PathBuf>,
        /// Output format.
        #[arg(long, value_enum, default_value_t = Format::Text)]
        format: Format,
    },
    /// Write the scenario's controller (design solved here, in f64) as
    /// source for the target: Rust constants for a no_std crate, or a C
    /// header for the C API. Exit 0 written; 2 invalid scenario or flag, a
    /// feature the target lacks, or an --out that exists (and no --force);
    /// 1 the scenario cannot be read or the output cannot be written.
    Export {
        /// The scenario TOML file; without it, the built-in paper scenario.
        scenario: Option<PathBuf>,
        /// Target language.
        #[arg(long, value_enum)]
        lang: Lang,
        /// Output file [default, or `-`: standard output]; written through
        /// a temporary name, so a failed export leaves an old file alone.
        #[arg(long, short)]
        out: Option<PathBuf>,
        /// C only: prefix of every name [default: from the scenario name].
        #[arg(long)]
        prefix: Option<String>,
        /// Replace an earlier export at --out (a file that is not one is
        /// never replaced).
        #[arg(long)]
        force: bool,
    },
}

/// What `tsfuzzy model` does.
#[derive(Debug, Subcommand)]
pub enum ModelCommand {
    /// Write the T-S model (rule base and consequents) as a MATLAB .fis or
    /// a fuzzylite .fll file: inputs z1..zn then u, one linear output per
    /// rule [a_i1 .. a_in b_i c_i].
    Export {
        /// A scenario TOML file, or a run folder (its scenario, and with
        /// --at end its adapted estimates).
        source: PathBuf,
        /// The format [default: from the extension of --out].
        #[arg(long, value_enum)]
        format: Option<ModelFormat>,
        /// The initial consequents or, from a run folder, as adapted at the
        /// last recorded row.
        #[arg(long, value_enum, default_value_t = ModelAt::Start)]
        at: ModelAt,
        /// Output file [default, or `-`: standard output].
        #[arg(long, short)]
        out: Option<PathBuf>,
        /// Replace an earlier export at --out.
        #[arg(long)]
        force: bool,
    },
    /// Write a scenario whose rule base and initial consequents come from a
    /// .fis or .fll model file.
    Import {
        /// The model file (.fis or .fll).
        file: PathBuf,
        /// The scenario to put it into.
        #[arg(long)]
        scenario: PathBuf,
        /// The new scenario file.
        #[arg(long, short)]
        out: PathBuf,
        /// Replace an earlier import or identification at --out.
        #[arg(long)]
        force: bool,
    },
    /// Fit the consequents over the scenario's rule base to recorded data
    /// (columns z1..zn, u, and dzn or t) by least squares; write a
    /// scenario with them as a_hat0, b_hat0 (and c_hat0).
    Identify {
        /// The data, a CSV file with a header (a run's trajectory.csv will
        /// do, with --u-column phi).
        data: PathBuf,
        /// The scenario whose rule base is fitted.
        #[arg(long)]
        scenario: PathBuf,
        /// The new scenario file.
        #[arg(long, short)]
        out: PathBuf,
        /// All rules at once (global) or each rule alone (local).
        #[arg(long, value_enum, default_value_t = IdentifyMethod::Global)]
        method: IdentifyMethod,
        /// Linear consequents, or affine ones with a constant c_i.
        #[arg(long, value_enum, default_value_t = ConsequentKind::Linear)]
        consequents: ConsequentKind,
        /// The column holding the plant's input, or a sum of columns (in a
        /// trajectory.csv the actuator's output is `phi`, and with a
        /// [disturbance] the plant gets `phi+d`).
        #[arg(long, default_value = "u")]
        u_column: String,
        /// Replace an earlier import or identification at --out.
        #[arg(long)]
        force: bool,
    },
}

/// Model file formats.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum ModelFormat {
    /// MATLAB Fuzzy Logic Toolbox .fis.
    Fis,
    /// fuzzylite FLL.
    Fll,
}

impl ModelFormat {
    /// The file extension of the format.
    pub fn ext(self) -> &'static str {
        match self {
            ModelFormat::Fis => "fis",
            ModelFormat::Fll => "fll",
        }
    }
}

/// Which consequents `model export` writes.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum ModelAt {
    /// The initial estimates.
    Start,
    /// As adapted at the end of a run.
    End,
}

/// `model identify --method`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum IdentifyMethod {
    /// All rules at once, the regressors weighted by h_i.
    Global,
    /// Each rule alone, weighted by h_i.
    Local,
}

/// `model identify --consequents`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum ConsequentKind {
    /// a_i . z + b_i u.
    Linear,
    /// a_i . z + b_i u + c_i.
    Affine,
}

/// Languages of `tsfuzzy export`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum Lang {
    /// `pub const` items for a no_std Rust crate.
    Rust,
    /// A header of `static const` arrays and a `TsfuzzyConfig` for the C API.
    C,
}

#[derive(Debug, Subcommand)]
pub enum SweepCommand {
    /// Merge the sweep.csv of shard folders into one, in run order; fails
    /// on missing or duplicated runs.
    Merge {
        /// The shard folders.
        #[arg(required = true)]
        dirs: Vec<PathBuf>,
        /// Output folder for the merged sweep.csv.
        #[arg(long, short, default_value = "sweep-merged")]
        out: PathBuf,
        /// Replace a sweep already in --out (only a sweep's files are
        /// replaced; --out may not be one of the shards).
        #[arg(long)]
        force: bool,
    },
}

/// Report formats.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum Format {
    /// Human-readable text.
    Text,
    /// One JSON object, for scripts.
    Json,
}
