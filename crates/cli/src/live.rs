//! `diffbot node` and `diffbot robot`: the navigator as a ROS 2 node, and the simulator as
//! a ROS 2 robot (`ros2-node`). They run until told to stop: SIGINT and SIGTERM end them
//! cleanly (a zero command sent, the robot's files written), not abruptly as they end the
//! other commands.

use std::path::PathBuf;
use std::process::ExitCode;
use std::sync::Arc;
use std::sync::atomic::AtomicBool;

use anyhow::Context as _;
use atomic_write::Outputs;
use planning::{Algorithm, Pose, World};
use ros2_node::{Brain, Ended, Network, NodeConfig, NodeOptions, Outcome, RobotOptions};

use crate::files::OutputFolder;
use crate::print;

/// `diffbot node`'s arguments.
#[derive(Debug, Clone, clap::Args)]
pub struct NodeArgs {
    /// ROS 2 domain id (0 to 232); default $ROS_DOMAIN_ID, else 0.
    #[arg(long)]
    pub domain: Option<u16>,
    /// Talk on loopback only: bind 127.0.0.1, discover peers by unicast to 127.0.0.1.
    #[arg(long)]
    pub loopback: bool,
    /// Plan on this map_server map (YAML) rather than one from /map.
    #[arg(long, value_name = "FILE.yaml", conflicts_with = "scenario")]
    pub map: Option<PathBuf>,
    /// Take the world, robot, planner, controller, navigation and localization settings
    /// from this scenario; its start is the localizer's initial pose (its goal is not
    /// used).
    #[arg(long, value_name = "FILE.toml")]
    pub scenario: Option<PathBuf>,
    /// Planner of each goal's first path (default: the scenario's, else lattice).
    #[arg(long, value_parser = crate::parse_planner)]
    pub planner: Option<Algorithm>,
    /// Send geometry_msgs/TwistStamped on /cmd_vel (Jazzy's TurtleBot3) rather than Twist.
    #[arg(long)]
    pub twist_stamped: bool,
    /// Follow /clock (a simulator's time) rather than the wall clock.
    #[arg(long)]
    pub use_sim_time: bool,
    /// Stop the robot when odometry or scans are older than this (s).
    #[arg(long, value_name = "SECONDS", value_parser = positive_seconds)]
    pub stale: Option<f64>,
    /// Drive to this goal (map frame) as soon as the map and odometry are in: X,Y,THETA.
    #[arg(long, value_parser = parse_pose, allow_hyphen_values = true)]
    pub goal: Option<Pose>,
    /// End once the first goal ends: exit 0 reached, 1 not.
    #[arg(long)]
    pub once: bool,
    /// End after this many seconds on the node's clock.
    #[arg(long, value_name = "SECONDS", value_parser = positive_seconds)]
    pub max_time: Option<f64>,
    /// Cells of /map whose occupancy is unknown are free (default: obstacles).
    #[arg(long)]
    pub unknown_free: bool,
    /// Print the node's timing (scan to command, command period) on stdout at the end.
    #[arg(long)]
    pub timing: bool,
    /// Do not localize: take map → odom from /tf (another localizer) or /initialpose,
    /// rather than run AMCL and publish map → odom, /amcl_pose and /particle_cloud.
    #[arg(long)]
    pub no_localization: bool,
}

/// `diffbot robot`'s arguments.
#[derive(Debug, Clone, clap::Args)]
pub struct RobotArgs {
    /// Scenario file (TOML): the world as it is (hidden obstacles, people walking by), the
    /// robot, its start and the simulator.
    pub scenario: PathBuf,
    /// ROS 2 domain id (0 to 232); default $ROS_DOMAIN_ID, else 0.
    #[arg(long)]
    pub domain: Option<u16>,
    /// Talk on loopback only: bind 127.0.0.1, discover peers by unicast to 127.0.0.1.
    #[arg(long)]
    pub loopback: bool,
    /// Run this many times faster than real time (/clock says the simulated time).
    #[arg(long, default_value_t = 1.0, value_parser = parse_rate)]
    pub rate: f64,
    /// Simulator backend, overriding the scenario's `[sim] backend`.
    #[arg(long, value_enum)]
    pub sim: Option<crate::SimBackend>,
    /// Seed of the simulator's noise; default the scenario's seed.
    #[arg(long)]
    pub seed: Option<u64>,
    /// End after this many simulated seconds.
    #[arg(long, value_name = "SECONDS", value_parser = positive_seconds)]
    pub duration: Option<f64>,
    /// End once the robot stands at the scenario's goal (exit 1 if it does not get there).
    #[arg(long)]
    pub until_goal: bool,
    /// A command older than this (simulated s) is dropped to zero.
    #[arg(long, value_name = "SECONDS", default_value_t = ros2_node::CMD_TIMEOUT, value_parser = positive_seconds)]
    pub cmd_timeout: f64,
    /// Take geometry_msgs/TwistStamped on /cmd_vel rather than Twist.
    #[arg(long)]
    pub twist_stamped: bool,
    /// Publish the scenario's map, as the planner knows it, on /map (latched).
    #[arg(long)]
    pub serve_map: bool,
    /// Write NAME.live.json (the run judged on the truth) and NAME.live.csv here.
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Also write the run as NAME.mcap (ROS 2 messages: truth, odometry, commands,
    /// scans, the map), with --out.
    #[arg(long, requires = "out")]
    pub mcap: bool,
}

fn positive_seconds(text: &str) -> Result<f64, String> {
    match text.parse::<f64>() {
        Ok(s) if s.is_finite() && s > 0.0 && s <= 1e7 => Ok(s),
        _ => Err(format!(
            "{text:?} is not a number of seconds above 0 (at most 1e7)"
        )),
    }
}

fn parse_rate(text: &str) -> Result<f64, String> {
    match text.parse::<f64>() {
        Ok(r) if r.is_finite() && (0.01..=1000.0).contains(&r) => Ok(r),
        _ => Err(format!("{text:?} is not a rate from 0.01 to 1000")),
    }
}

/// `X,Y,THETA` (m, m, rad).
pub fn parse_pose(text: &str) -> Result<Pose, String> {
    let parts: Vec<&str> = text.split(',').map(str::trim).collect();
    let numbers: Option<Vec<f64>> = parts.iter().map(|p| p.parse::<f64>().ok()).collect();
    match numbers.as_deref() {
        Some(&[x, y, theta])
            if [x, y, theta]
                .iter()
                .all(|v| v.is_finite() && v.abs() <= mission::MAX_COORDINATE) =>
        {
            Ok(Pose::new(x, y, theta))
        }
        _ => Err(format!("{text:?} is not X,Y,THETA: three numbers")),
    }
}

/// The domain id: the flag, else `ROS_DOMAIN_ID`, else 0; at most 232, as RTPS's port
/// mapping allows.
fn domain(flag: Option<u16>) -> anyhow::Result<u16> {
    let id = match flag {
        Some(d) => d,
        None => match std::env::var("ROS_DOMAIN_ID") {
            Ok(v) if !v.trim().is_empty() => v.trim().parse().map_err(|_| {
                anyhow::anyhow!("ROS_DOMAIN_ID={}: not a domain id", crate::shown(&v))
            })?,
            _ => 0,
        },
    };
    anyhow::ensure!(id <= 232, "domain id {id}: must be 0 to 232");
    Ok(id)
}

fn network(loopback: bool) -> Network {
    if loopback {
        Network::Loopback
    } else {
        Network::All
    }
}

/// SIGINT and SIGTERM set the flag the loops watch.
fn stop_flag() -> anyhow::Result<Arc<AtomicBool>> {
    use signal_hook::consts::{SIGINT, SIGTERM};
    let stop = Arc::new(AtomicBool::new(false));
    for signal in [SIGINT, SIGTERM] {
        signal_hook::flag::register(signal, Arc::clone(&stop))
            .context("cannot watch for signals")?;
    }
    Ok(stop)
}

fn log(line: &str) {
    print::to_stderr(&format!("diffbot: {line}"));
}

/// `diffbot node`.
pub fn node(args: &NodeArgs) -> anyhow::Result<ExitCode> {
    let domain = domain(args.domain)?;
    let (mut config, world) = node_config(args)?;
    if let Some(stale) = args.stale {
        config.stale_after = stale;
    }
    let mut options = NodeOptions::new(domain);
    options.network = network(args.loopback);
    options.twist_stamped = args.twist_stamped;
    options.use_sim_time = args.use_sim_time;
    options.goal = args.goal;
    options.once = args.once;
    options.max_time = args.max_time;
    options.map_from_wire = world.is_none();
    options.unknown_is_free = args.unknown_free;
    let mut brain = Brain::new(config);
    if let Some(w) = world {
        brain.set_map(w);
    }
    let stop = stop_flag()?;
    let run = ros2_node::run_node(&mut brain, &options, &stop, &mut log)?;
    if args.timing {
        print::out(&format!("{}\n", timing_json(&run.timing)))?;
    }
    Ok(ExitCode::from(match run.ended {
        Ended::Goal(Outcome::GaveUp(_)) => 1,
        _ => 0,
    }))
}

/// The node's settings and, when given one, its world: from a scenario, a map file, or
/// the TurtleBot3's defaults (the map then comes on /map). It localizes unless told
/// `--no-localization` (or, with a scenario, as [`NodeConfig::from_scenario`] says).
fn node_config(args: &NodeArgs) -> anyhow::Result<(NodeConfig, Option<World>)> {
    if let Some(file) = &args.scenario {
        let mut s = crate::files::load(file)?;
        if let Some(a) = args.planner {
            s = s.with_algorithm(a);
        }
        if args.no_localization {
            s = s.with_localization(false);
        }
        return Ok((NodeConfig::from_scenario(&s), Some(s.world)));
    }
    let config = NodeConfig::turtlebot3(args.planner.unwrap_or(Algorithm::Lattice))
        .with_localization(!args.no_localization);
    let world = match &args.map {
        Some(yaml) => {
            let grid = ros_map::load(yaml)?;
            Some(World::on_map(
                planning::GridObstacles::new(grid, args.unknown_free),
                vec![],
            ))
        }
        None => None,
    };
    Ok((config, world))
}

fn timing_json(t: &ros2_node::Timing) -> String {
    let q = |v: &[f64], p: f64| ros2_node::timing::quantile(v, p);
    serde_json::json!({
        "scans": t.scan_processing.len(),
        "commands": t.command_periods.len() + 1,
        "scan_processing_ms": {"median": q(&t.scan_processing, 0.5), "p99": q(&t.scan_processing, 0.99)},
        "scan_to_command_ms": {"median": q(&t.scan_to_command, 0.5), "p99": q(&t.scan_to_command, 0.99)},
        "command_period_ms": {"median": q(&t.command_periods, 0.5), "p01": q(&t.command_periods, 0.01), "p99": q(&t.command_periods, 0.99)},
        "commands_sent": t.commands_sent,
        "received": {"odometry": arrivals(&t.odometry), "scans": arrivals(&t.scans)},
    })
    .to_string()
}

fn arrivals(a: &ros2_node::timing::Arrivals) -> serde_json::Value {
    serde_json::json!({"count": a.count, "first_stamp": a.first, "last_stamp": a.last})
}

/// `diffbot robot`.
pub fn robot(args: &RobotArgs) -> anyhow::Result<ExitCode> {
    let domain = domain(args.domain)?;
    let s = scenario::Scenario::load_with(&args.scenario, args.sim.map(Into::into))?;
    let mut outputs = Outputs::new();
    outputs.inputs(&s.inputs())?;
    let name = scenario::file_stem(&s.name);
    let folder = args.out.as_deref().map(OutputFolder::create).transpose()?;
    let files = args.out.as_ref().map(|dir| {
        (
            dir.join(format!("{name}.live.json")),
            dir.join(format!("{name}.live.csv")),
        )
    });
    if let Some((json, csv)) = &files {
        outputs.declare(json)?;
        outputs.declare(csv)?;
    }
    let mcap_file = args
        .out
        .as_ref()
        .filter(|_| args.mcap)
        .map(|dir| dir.join(format!("{name}.mcap")));
    if let Some(f) = &mcap_file {
        outputs.declare(f)?;
    }
    let options = RobotOptions {
        network: network(args.loopback),
        rate: args.rate,
        seed: args.seed.unwrap_or(s.seed),
        duration: args.duration,
        until_goal: args.until_goal,
        cmd_timeout: args.cmd_timeout,
        twist_stamped: args.twist_stamped,
        serve_map: args.serve_map,
        record_scans: args.mcap,
        ..RobotOptions::new(domain)
    };
    let stop = stop_flag()?;
    let run = ros2_node::run_robot(&s, &options, &stop, &mut log)?;
    let summary = &run.summary;
    log(&format!(
        "ran {:.1} s: {}, {} contact, goal error {:.3} m",
        summary.duration,
        if summary.reached {
            "reached"
        } else {
            "not at the goal"
        },
        if summary.collided { "in" } else { "no" },
        summary.final_position_error
    ));
    if let Some((json, csv)) = &files {
        outputs.put(json, summary.to_json().as_bytes())?;
        outputs.put(csv, run.to_csv().as_bytes())?;
        if let Some(f) = &mcap_file {
            let rows = run.track_rows();
            let files = crate::export::RunFiles {
                path: None,
                tree_csv: None,
                rows: &rows,
                scans: &run.scans,
                tracked: false,
                localization: &[],
            };
            log(&crate::export::stage(&s, files, f, &mut outputs)?);
        }
        outputs.commit()?;
        if let Some(f) = folder {
            f.keep();
        }
    }
    let failed = summary.collided || (args.until_goal && !summary.reached);
    Ok(ExitCode::from(u8::from(failed)))
}
