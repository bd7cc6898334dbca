//! `diffbot`: the command line over the libraries. It parses arguments, loads and checks
//! files, calls the planner and simulator, writes results atomically and maps outcomes to
//! the exit codes of contract §6:
//!
//! | code | meaning |
//! |---|---|
//! | 0 | path found / goal reached |
//! | 1 | no path found / goal not reached, or the robot collided |
//! | 2 | bad input (scenario, path file, arguments) or an output that could not be written |
//! | 141 | standard output was a pipe its reader closed (ended quietly, nothing written) |
mod bench;
mod commands;
mod episodes;
mod export;
mod figures;
mod files;
mod flags;
mod live;
mod print;

use std::path::PathBuf;
use std::process::ExitCode;

use clap::{Parser, Subcommand};

/// diffbot's version and the git commit it was built from (`0.0.0+g1a2b3c4d5e6f`).
pub const VERSION: &str = env!("DIFFBOT_VERSION");

/// Motion planning and tracking for differential-drive robots.
#[derive(Debug, Parser)]
#[command(name = "diffbot", version = VERSION, about)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

/// The exit codes of a command that writes files and either succeeds or refuses its input.
const EXIT_TOOL: &str = "Exit codes:\n  0    done\n  2    bad input (scenario, files, arguments) or an output that could not be written\n  130  interrupted by SIGINT (143: SIGTERM); no output written\n  141  standard output was a pipe its reader closed: ended quietly, no output written";
/// `plan`'s exit codes.
const EXIT_PLAN: &str = "Exit codes:\n  0    path found\n  1    no path within the budget or the time limit, the start and goal not connected, or a path of more than 10^6 rows\n  2    bad input (scenario, arguments) or an output that could not be written\n  130  interrupted by SIGINT (143: SIGTERM); no output written\n  141  standard output was a pipe its reader closed: ended quietly, no output written";
/// `track`'s and `run`'s exit codes.
const EXIT_DRIVE: &str = "Exit codes:\n  0    goal reached without contact\n  1    no path found, or the goal not reached: collided, stopped by the watchdog, held by the monitor, or given up (the reason on stderr)\n  2    bad input (scenario, path file, arguments) or an output that could not be written\n  130  interrupted by SIGINT (143: SIGTERM); no output written\n  141  standard output was a pipe its reader closed: ended quietly, no output written";

#[derive(Debug, Subcommand)]
enum Command {
    /// Plan a path (with the scenario's planner, or --planner) and write the path file.
    #[command(after_help = EXIT_PLAN)]
    Plan(flags::PlanArgs),
    /// Simulate tracking a path file; write the track log and summary.
    #[command(after_help = EXIT_DRIVE)]
    Track(flags::TrackArgs),
    /// Benchmark planners over scenarios and seeds (in parallel): runs CSV, table, OMPL logs.
    #[command(after_help = EXIT_TOOL)]
    Bench(bench::Options),
    /// Join the shard files of a sharded benchmark (`bench --shard I/N` or `episodes
    /// --shard I/N`) into the files the unsharded command writes (bar its wall times).
    #[command(after_help = EXIT_TOOL)]
    Merge {
        /// The shard files (bench-shard-I-of-N.json or episodes-shard-I-of-N.json), all N
        /// of them, in any order.
        #[arg(required = true)]
        shards: Vec<PathBuf>,
        /// Output folder.
        #[arg(long, default_value = benchmark::DEFAULT_OUT)]
        out: PathBuf,
    },
    /// Draw the position errors of several track logs (one per controller) in one figure.
    #[command(after_help = EXIT_TOOL)]
    Compare {
        /// Scenario file (TOML).
        scenario: PathBuf,
        /// Track logs as LABEL=FILE.
        #[arg(required = true)]
        tracks: Vec<String>,
        /// Output folder for NAME.10-controllers.svg/.png.
        #[arg(long)]
        out: PathBuf,
    },
    /// Draw the figures of an earlier run from the files in its folder.
    #[command(after_help = EXIT_TOOL)]
    Plot {
        /// Scenario file (TOML).
        scenario: PathBuf,
        /// Folder holding NAME.path.csv, NAME.tree.csv and NAME.track.csv (any of them);
        /// the figures are written there.
        dir: PathBuf,
    },
    /// Replay an earlier run as NAME.gif in its folder: the tree growing, then the robot
    /// driving (odometry's ghost where it drifts).
    #[command(after_help = EXIT_TOOL)]
    Animate {
        /// Scenario file (TOML).
        scenario: PathBuf,
        /// Folder of the run (NAME.track.csv, NAME.path.csv, NAME.tree.csv).
        dir: PathBuf,
        /// Width of the animation in pixels (64 to 2000).
        #[arg(long, default_value_t = plot::DEFAULT_GIF_WIDTH, value_parser = clap::value_parser!(u32).range(i64::from(plot::GIF_WIDTHS.0)..=i64::from(plot::GIF_WIDTHS.1)))]
        width: u32,
    },
    /// Write an earlier run's files (NAME.track.csv, and NAME.path.csv and NAME.tree.csv
    /// when there) in DIR as NAME.mcap: ROS 2 messages for Foxglove and ros2 bag.
    #[command(after_help = EXIT_TOOL)]
    Export {
        /// Scenario file (TOML).
        scenario: PathBuf,
        /// Folder of the run.
        dir: PathBuf,
    },
    /// The navigation benchmark: seeded episodes with obstacles the map does not show
    /// dropped on the planned path (and people crossing it); the robot navigates each.
    /// Writes episodes.csv and episodes.md (the same bytes for the same inputs) and
    /// episodes-timing.csv (each replan's wall time) into --out.
    #[command(after_help = EXIT_TOOL)]
    Episodes(episodes::Options),
    /// Plan, then track, writing every file and figure into a folder.
    #[command(after_help = EXIT_DRIVE)]
    Run(flags::RunArgs),
    /// The navigator as a ROS 2 node: plans to each /goal_pose on /map (or --map,
    /// --scenario) and drives the robot on /cmd_vel from /odom and /scan, replanning round
    /// what the map lacks, until SIGINT or SIGTERM (docs/ros2.md).
    #[command(after_help = EXIT_NODE)]
    Node(live::NodeArgs),
    /// The simulator as a ROS 2 robot: publishes what Gazebo's TurtleBot3 does (/odom,
    /// /scan, /tf, /tf_static, /joint_states, /clock) and follows /cmd_vel, in the
    /// scenario's true world, until SIGINT, SIGTERM, --duration or --until-goal.
    #[command(after_help = EXIT_ROBOT)]
    Robot(live::RobotArgs),
}

/// `node`'s exit codes.
const EXIT_NODE: &str = "Exit codes:\n  0    stopped by SIGINT or SIGTERM (a zero command sent first), --max-time reached, or (--once) the goal reached\n  1    (--once) the goal given up: no path, blocked, stopped by the watchdog\n  2    bad input (scenario, map, arguments) or DDS could not start";

/// `robot`'s exit codes.
const EXIT_ROBOT: &str = "Exit codes:\n  0    ended (SIGINT, SIGTERM, --duration, --until-goal) without contact, and (--until-goal) at the goal; files written\n  1    a contact, or (--until-goal) not at the goal; files written\n  2    bad input (scenario, arguments), DDS could not start, or an output that could not be written";

/// `--time-limit`: seconds, within the scenario field's range.
pub fn parse_time_limit(text: &str) -> Result<f64, String> {
    in_range(text, "planner.time_limit", "a number of seconds")
}

/// `--clearance-weight`: within the scenario field's range.
pub fn parse_clearance_weight(text: &str) -> Result<f64, String> {
    in_range(text, "planner.clearance_weight", "a number")
}

/// A flag's number, `what` it should be, within the range of the scenario `field` it
/// overrides.
fn in_range(text: &str, field: &str, what: &str) -> Result<f64, String> {
    let value: f64 = text
        .parse()
        .map_err(|_| format!("{text:?} is not {what}"))?;
    scenario::ranges::check(field, value)?;
    Ok(value)
}

pub fn parse_planner(name: &str) -> Result<planning::Algorithm, String> {
    planning::Algorithm::from_name(name).ok_or_else(|| {
        format!(
            "unknown planner {name:?} (known: {})",
            planning::Algorithm::names()
        )
    })
}

/// The `--sim` values.
#[derive(Debug, Clone, Copy, clap::ValueEnum)]
pub(crate) enum SimBackend {
    /// Exact unicycle behind the motor model.
    Kinematic,
    /// Rigid body on rapier2d with slipping tyres.
    Dynamic,
}

impl From<SimBackend> for sim::Backend {
    fn from(b: SimBackend) -> Self {
        match b {
            SimBackend::Kinematic => sim::Backend::Kinematic,
            SimBackend::Dynamic => sim::Backend::Dynamic,
        }
    }
}

/// The exit code of a command whose standard output was a pipe its reader closed: 128 +
/// SIGPIPE, what a shell reports for a command the signal ended.
pub const CLOSED_PIPE: u8 = 141;

/// How every command prints a name from a file or the command line (one implementation,
/// the scenario reader's).
pub use scenario::shown;

/// On SIGINT or SIGTERM: remove every staged output (a commit under way finishes first)
/// and exit 128 + the signal, as a shell reports it.
fn exit_cleanly_on_signals() {
    use signal_hook::consts::{SIGINT, SIGTERM};
    let Ok(mut signals) = signal_hook::iterator::Signals::new([SIGINT, SIGTERM]) else {
        return;
    };
    std::thread::spawn(move || {
        if let Some(signal) = signals.forever().next() {
            atomic_write::abandon();
            print::to_stderr("diffbot: interrupted; no output written");
            std::process::exit(128 + signal);
        }
    });
}

fn main() -> ExitCode {
    let cli = match Cli::try_parse() {
        Ok(cli) => cli,
        Err(e) => {
            // Help and version go to stdout with 0; usage errors are bad input.
            let code = if e.use_stderr() { 2 } else { 0 };
            let _ = e.print();
            return ExitCode::from(code);
        }
    };
    // The live commands stop cleanly on a signal themselves.
    if !matches!(cli.command, Command::Node(_) | Command::Robot(_)) {
        exit_cleanly_on_signals();
    }
    match run(cli) {
        Ok(code) => code,
        // A reader that closed the pipe wants no more: end quietly, as coreutils do.
        Err(e) if print::closed_pipe(&e) => ExitCode::from(CLOSED_PIPE),
        Err(e) => {
            print::to_stderr(&format!("diffbot: error: {e:#}"));
            ExitCode::from(2)
        }
    }
}

fn run(cli: Cli) -> anyhow::Result<ExitCode> {
    match cli.command {
        Command::Plan(args) => commands::plan(&args),
        Command::Track(args) => commands::track(&args),
        Command::Plot { scenario, dir } => figures::plot(&scenario, &dir),
        Command::Compare {
            scenario,
            tracks,
            out,
        } => figures::compare(&scenario, &tracks, &out),
        Command::Bench(options) => bench::command(&options),
        Command::Merge { shards, out } => bench::merge(&shards, &out),
        Command::Episodes(options) => episodes::episodes(&options),
        Command::Run(args) => commands::run(&args),
        Command::Node(args) => live::node(&args),
        Command::Robot(args) => live::robot(&args),
        Command::Export { scenario, dir } => export::export(&scenario, &dir),
        Command::Animate {
            scenario,
            dir,
            width,
        } => figures::animate(&scenario, &dir, width),
    }
}
