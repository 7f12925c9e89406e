//! `rheodem bench terms`: what each optional term of the law costs per step of a dense scene,
//! with the full kernel (every term switched at run time) and with the scene-minimal kernel
//! that the scene selects ([`crate::engine::kernel`]).
//!
//! The scene (by default the committed `bench/paper_n1000`: N = 1000, φ = 0.60, the paper's
//! parameters) is run in these configurations:
//!
//! | configuration | what changes |
//! |---|---|
//! | `all` | the scene as it is (the paper's scene: tangential, roll and twist on, frictionless, in a fluid) |
//! | `no_tangential` | `tangential = false` |
//! | `no_roll` | `roll = false` |
//! | `no_twist` | `twist = false` |
//! | `no_torques` | all three off: no torque at all |
//! | `friction` | `friction_angle = 0.5` (only when the scene is frictionless; else `frictionless`, 0) |
//!
//! Each configuration first runs `--warmup` steps (creating its interactions) and is saved; every
//! measurement restores that state, takes one untimed step (the neighbour list is rebuilt after
//! a restore) and times `--steps` steps. The measurements alternate — every configuration with
//! both kernels, the order of the two kernels swapped each round — for `--repeats` rounds, and
//! the fastest of each is kept: on a shared machine noise only ever adds time. Two clocks are
//! read: wall time, and the time the process's threads were on a CPU
//! (`CLOCK_PROCESS_CPUTIME_ID`), which leaves out the time other processes took the cores
//! (with one thread, the two agree on a quiet machine). The cost of a term is the difference
//! between the configuration with it and the one without, in ms/step and as a share of the step
//! with it. Both kernels of a configuration must end in the same bits
//! (positions, velocities, spins, forces, torques of every body): the table says so.
//!
//! Outputs in `--out`: `configurations.csv` (one row per configuration), `term_costs.csv` (one
//! row per term) and `measurements.csv` (every timing).

use std::io::Write;
use std::path::{Path, PathBuf};
use std::time::Instant;

use clap::{Args, Subcommand};

use crate::config::scene::{Scene, TimeStep};
use crate::engine::kernel::Kernel;
use crate::engine::simulation::{Simulation, Snapshot};
use crate::error::{ConfigError, Error};

/// `rheodem bench …`
#[derive(Debug, Args)]
pub struct BenchArgs {
    /// Which benchmark.
    #[command(subcommand)]
    pub what: BenchCommand,
}

/// Which benchmark.
#[derive(Debug, Subcommand)]
pub enum BenchCommand {
    /// The cost of each term of the law (tangential force, roll, twist, all torques, friction)
    /// per step of a dense scene, with the full kernel and with the scene's specialised kernel:
    /// a table, OUT/configurations.csv, OUT/term_costs.csv and OUT/measurements.csv.
    Terms(TermsArgs),
    /// The two-thread speedup this machine gives right now to an ideal parallel loop
    /// (independent arithmetic, no shared data): the yardstick for the engine's 2-thread /
    /// 1-thread ratio.
    Scaling(crate::bench::scaling::ScalingArgs),
    /// Steps, cost per step and CPU time of the shear of a strain-10 point for the leapfrog,
    /// the implicit and the coupled integrators, side by side on the paper's St
    /// (the method: `src/bench/coupled.rs`): a table and OUT/coupled.csv.
    Coupled(crate::bench::coupled::CoupledArgs),
}

/// Options of `rheodem bench terms`.
#[derive(Debug, Clone, Args)]
pub struct TermsArgs {
    /// The scene file (a fixed dt is needed).
    #[arg(long, default_value = "bench/paper_n1000/scene.toml")]
    pub scene: PathBuf,
    /// Timed steps per measurement.
    #[arg(long, default_value_t = 20)]
    pub steps: u64,
    /// Steps run once per configuration before any measurement.
    #[arg(long, default_value_t = 2)]
    pub warmup: u64,
    /// Rounds of measurements; the fastest of each configuration and kernel is kept.
    #[arg(long, default_value_t = 15)]
    pub repeats: usize,
    /// Threads of the pair loop and the integration.
    #[arg(long, default_value_t = 1)]
    pub threads: usize,
    /// Output directory.
    #[arg(short, long)]
    pub out: PathBuf,
}

/// Run a bench command.
pub fn run_bench(args: BenchArgs) -> Result<(), Error> {
    match args.what {
        BenchCommand::Terms(a) => {
            let report = run_terms(&a)?;
            print!("{}", report.table());
            for f in report.write(&a.out)? {
                println!("wrote {}", f.display());
            }
            Ok(())
        }
        BenchCommand::Scaling(a) => crate::bench::scaling::run_scaling(&a),
        BenchCommand::Coupled(a) => crate::bench::coupled::run_coupled_bench(&a),
    }
}

/// One configuration of the scene.
#[derive(Debug, Clone)]
pub struct Configuration {
    /// Short name (`all`, `no_roll`, …).
    pub name: &'static str,
    /// The scene as run.
    pub scene: Scene,
}

/// The configurations of `scene` that isolate each term, `all` first.
pub fn configurations(scene: &Scene) -> Vec<Configuration> {
    let with = |name, f: &dyn Fn(&mut Scene)| {
        let mut s = scene.clone();
        f(&mut s);
        Configuration { name, scene: s }
    };
    let mut out = vec![
        with("all", &|_| {}),
        with("no_tangential", &|s| s.law.tangential = false),
        with("no_roll", &|s| s.law.roll = false),
        with("no_twist", &|s| s.law.twist = false),
        with("no_torques", &|s| {
            s.law.tangential = false;
            s.law.roll = false;
            s.law.twist = false;
        }),
    ];
    if scene.material.friction_angle == 0. {
        out.push(with("friction", &|s| s.material.friction_angle = 0.5));
    } else {
        out.push(with("frictionless", &|s| s.material.friction_angle = 0.0));
    }
    out
}

/// What one configuration measured.
#[derive(Debug, Clone)]
pub struct ConfigurationResult {
    /// Its name.
    pub name: &'static str,
    /// The kernel the scene selects.
    pub kernel: Kernel,
    /// Interactions and asperity contacts at the end of the last measurement.
    pub interactions: usize,
    /// Asperity contacts then.
    pub contacts: usize,
    /// Fastest ms/step of the full kernel, wall time.
    pub full_ms: f64,
    /// Fastest ms/step of the selected kernel, wall time.
    pub specialised_ms: f64,
    /// Fastest on-CPU ms/step of the full kernel (NaN where the system does not say).
    pub full_cpu_ms: f64,
    /// Fastest on-CPU ms/step of the selected kernel.
    pub specialised_cpu_ms: f64,
    /// Whether both kernels ended every measurement in the same bits.
    pub identical: bool,
}

/// The cost of one term.
#[derive(Debug, Clone)]
pub struct TermCost {
    /// The term.
    pub term: &'static str,
    /// Configuration with the term.
    pub with: &'static str,
    /// Configuration without it.
    pub without: &'static str,
    /// ms/step with minus without, full kernel.
    pub full_ms: f64,
    /// The same as a percentage of the step with the term.
    pub full_percent: f64,
    /// ms/step with minus without, specialised kernels.
    pub specialised_ms: f64,
    /// The same as a percentage of the step with the term.
    pub specialised_percent: f64,
    /// The full kernel's cost in on-CPU ms/step.
    pub full_cpu_ms: f64,
    /// The same as a percentage of the on-CPU step with the term.
    pub full_cpu_percent: f64,
    /// The specialised kernels' cost in on-CPU ms/step.
    pub specialised_cpu_ms: f64,
    /// The same as a percentage of the on-CPU step with the term.
    pub specialised_cpu_percent: f64,
}

/// Everything `rheodem bench terms` measured.
#[derive(Debug, Clone)]
pub struct TermsReport {
    /// The options.
    pub args: TermsArgs,
    /// Number of spheres.
    pub particles: usize,
    /// Per configuration.
    pub configurations: Vec<ConfigurationResult>,
    /// Per term.
    pub terms: Vec<TermCost>,
    /// Every timing: (round, configuration, kernel name, wall ms/step, on-CPU ms/step).
    pub measurements: Vec<(usize, &'static str, String, f64, f64)>,
}

/// One measurement: restore, one untimed step, `steps` timed steps. Returns wall and on-CPU
/// ms/step (NaN when unknown) and the simulation at the end.
fn measure(start: &Snapshot, kernel: Kernel, steps: u64) -> Result<(f64, f64, Simulation), Error> {
    let mut sim = Simulation::from_snapshot(start.clone());
    sim.kernel = kernel;
    sim.step()?;
    let (t0, c0) = (Instant::now(), super::process_cpu_seconds());
    for _ in 0..steps {
        sim.step()?;
    }
    let ms = 1e3 * t0.elapsed().as_secs_f64() / steps as f64;
    let cpu_ms = match (c0, super::process_cpu_seconds()) {
        (Some(a), Some(b)) => 1e3 * (b - a).max(0.0) / steps as f64,
        _ => f64::NAN,
    };
    Ok((ms, cpu_ms, sim))
}

fn finite_or_nan(x: f64) -> f64 {
    if x.is_finite() {
        x
    } else {
        f64::NAN
    }
}

/// Run the benchmark.
pub fn run_terms(args: &TermsArgs) -> Result<TermsReport, Error> {
    let bad = |field: &str, value: String, why: &str| Error::Config {
        path: "rheodem bench terms".into(),
        source: ConfigError::new(field, value, why),
    };
    if args.steps == 0 {
        return Err(bad("--steps", "0".into(), "must be >= 1"));
    }
    if args.repeats == 0 {
        return Err(bad("--repeats", "0".into(), "must be >= 1"));
    }
    if args.threads == 0 {
        return Err(bad("--threads", "0".into(), "must be >= 1"));
    }
    let scene = Scene::from_file(&args.scene)?;
    let dt = match scene.run.time_step {
        TimeStep::Fixed(dt) => dt,
        TimeStep::Stiffness { .. } => {
            return Err(Error::Config {
                path: args.scene.display().to_string(),
                source: ConfigError::new(
                    "run.timestepper",
                    "given",
                    "rheodem bench terms needs a fixed dt",
                ),
            })
        }
    };
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(args.threads)
        .build()
        .map_err(|e| bad("--threads", args.threads.to_string(), &e.to_string()))?;
    pool.install(|| run_in_pool(args, &scene, dt))
}

fn run_in_pool(args: &TermsArgs, scene: &Scene, dt: f64) -> Result<TermsReport, Error> {
    let configs = configurations(scene);
    let mut starts = Vec::new();
    for c in &configs {
        let mut sim = c.scene.simulation(dt);
        for _ in 0..args.warmup {
            sim.step()?;
        }
        starts.push((sim.kernel, sim.snapshot()));
    }
    let n = configs.len();
    let mut best = vec![[f64::INFINITY; 2]; n];
    let mut best_cpu = vec![[f64::INFINITY; 2]; n];
    let mut identical = vec![true; n];
    let mut ends = vec![(0, 0); n];
    let mut measurements = Vec::new();
    for round in 0..args.repeats {
        for (k, c) in configs.iter().enumerate() {
            let (selected, start) = &starts[k];
            let order = if round % 2 == 0 { [0, 1] } else { [1, 0] };
            let mut bits: [Option<Vec<u64>>; 2] = [None, None];
            for which in order {
                let kernel = if which == 0 {
                    Kernel::full()
                } else {
                    *selected
                };
                let (ms, cpu_ms, mut sim) = measure(start, kernel, args.steps)?;
                best[k][which] = best[k][which].min(ms);
                // f64::min ignores a NaN: unknown on-CPU times stay infinite, reported as NaN.
                best_cpu[k][which] = best_cpu[k][which].min(cpu_ms);
                measurements.push((round, c.name, kernel.name(), ms, cpu_ms));
                bits[which] = Some(sim.body_bits());
                ends[k] = (sim.interactions().len(), sim.contacts());
            }
            identical[k] &= bits[0] == bits[1];
        }
    }
    let results: Vec<ConfigurationResult> = configs
        .iter()
        .enumerate()
        .map(|(k, c)| ConfigurationResult {
            name: c.name,
            kernel: starts[k].0,
            interactions: ends[k].0,
            contacts: ends[k].1,
            full_ms: best[k][0],
            specialised_ms: best[k][1],
            full_cpu_ms: finite_or_nan(best_cpu[k][0]),
            specialised_cpu_ms: finite_or_nan(best_cpu[k][1]),
            identical: identical[k],
        })
        .collect();
    let find = |name: &str| results.iter().find(|r| r.name == name).expect("own name");
    let cost = |term, with: &'static str, without: &'static str| {
        let (w, wo) = (find(with), find(without));
        TermCost {
            term,
            with,
            without,
            full_ms: w.full_ms - wo.full_ms,
            full_percent: 100. * (w.full_ms - wo.full_ms) / w.full_ms,
            specialised_ms: w.specialised_ms - wo.specialised_ms,
            specialised_percent: 100. * (w.specialised_ms - wo.specialised_ms) / w.specialised_ms,
            full_cpu_ms: w.full_cpu_ms - wo.full_cpu_ms,
            full_cpu_percent: 100. * (w.full_cpu_ms - wo.full_cpu_ms) / w.full_cpu_ms,
            specialised_cpu_ms: w.specialised_cpu_ms - wo.specialised_cpu_ms,
            specialised_cpu_percent: 100. * (w.specialised_cpu_ms - wo.specialised_cpu_ms)
                / w.specialised_cpu_ms,
        }
    };
    let mut terms = vec![
        cost("tangential", "all", "no_tangential"),
        cost("roll", "all", "no_roll"),
        cost("twist", "all", "no_twist"),
        cost("all_torques", "all", "no_torques"),
    ];
    if configs.iter().any(|c| c.name == "friction") {
        terms.push(cost("friction", "friction", "all"));
    } else {
        terms.push(cost("friction", "all", "frictionless"));
    }
    Ok(TermsReport {
        args: args.clone(),
        particles: scene.spheres.len(),
        configurations: results,
        terms,
        measurements,
    })
}

impl TermsReport {
    /// The human-readable table.
    pub fn table(&self) -> String {
        let a = &self.args;
        let mut s = format!(
            "rheodem bench terms: {}, N = {}, {} timed steps, fastest of {} alternating rounds, {} thread(s)\n",
            a.scene.display(),
            self.particles,
            a.steps,
            a.repeats,
            a.threads
        );
        s += "ms/step: wall time (on-CPU time in brackets)\n";
        s += &format!(
            "{:<14} {:<38} {:>6} {:>5} {:>17} {:>17} {:>7} {:>5}\n",
            "configuration",
            "selected kernel",
            "inter.",
            "cont.",
            "full kernel",
            "selected kernel",
            "speedup",
            "same"
        );
        for r in &self.configurations {
            s += &format!(
                "{:<14} {:<38} {:>6} {:>5} {:>7.3} ({:>7.3}) {:>7.3} ({:>7.3}) {:>7.3} {:>5}\n",
                r.name,
                r.kernel.name(),
                r.interactions,
                r.contacts,
                r.full_ms,
                r.full_cpu_ms,
                r.specialised_ms,
                r.specialised_cpu_ms,
                r.full_ms / r.specialised_ms,
                if r.identical { "bits" } else { "NO" }
            );
        }
        s +=
            "cost of each term: configuration with it minus without it, ms/step and % of the step \
              with it; wall time (on-CPU time)\n";
        s += &format!(
            "{:<12} {:<26} {:>33} {:>33}\n",
            "term", "with - without", "full kernel", "selected kernels"
        );
        for t in &self.terms {
            s += &format!(
                "{:<12} {:<26} {:>6.3} {:>5.1} % ({:>6.3} {:>5.1} %) {:>6.3} {:>5.1} % ({:>6.3} {:>5.1} %)\n",
                t.term,
                format!("{} - {}", t.with, t.without),
                t.full_ms,
                t.full_percent,
                t.full_cpu_ms,
                t.full_cpu_percent,
                t.specialised_ms,
                t.specialised_percent,
                t.specialised_cpu_ms,
                t.specialised_cpu_percent
            );
        }
        s
    }

    /// Write the three CSV files into `dir`; returns their paths.
    pub fn write(&self, dir: &Path) -> Result<Vec<PathBuf>, Error> {
        let io = |p: &Path| {
            let p = p.display().to_string();
            move |source| Error::Io { path: p, source }
        };
        std::fs::create_dir_all(dir).map_err(io(dir))?;
        let mut files = Vec::new();
        let mut put = |name: &str, text: String| -> Result<(), Error> {
            let path = dir.join(name);
            let mut f = std::fs::File::create(&path).map_err(io(&path))?;
            f.write_all(text.as_bytes()).map_err(io(&path))?;
            files.push(path);
            Ok(())
        };
        let mut c = String::from(
            "configuration,kernel,tangential,roll,twist,friction,fluid,interactions,contacts,\
             steps,full_ms_per_step,specialised_ms_per_step,speedup,\
             full_cpu_ms_per_step,specialised_cpu_ms_per_step,identical\n",
        );
        for r in &self.configurations {
            let t = r.kernel.terms();
            let flag = |f: fn(&crate::law::terms::Terms) -> bool| match &t {
                Some(t) => (f(t) as u8).to_string(),
                None => String::new(),
            };
            c += &format!(
                "{},{},{},{},{},{},{},{},{},{},{:.6},{:.6},{:.6},{:.6},{:.6},{}\n",
                r.name,
                r.kernel.name(),
                flag(|t| t.tangential),
                flag(|t| t.roll),
                flag(|t| t.twist),
                flag(|t| t.friction),
                flag(|t| t.fluid),
                r.interactions,
                r.contacts,
                self.args.steps,
                r.full_ms,
                r.specialised_ms,
                r.full_ms / r.specialised_ms,
                r.full_cpu_ms,
                r.specialised_cpu_ms,
                r.identical
            );
        }
        put("configurations.csv", c)?;
        let mut t = String::from(
            "term,with,without,full_cost_ms_per_step,full_cost_percent,\
             specialised_cost_ms_per_step,specialised_cost_percent,\
             full_cost_cpu_ms_per_step,full_cost_cpu_percent,\
             specialised_cost_cpu_ms_per_step,specialised_cost_cpu_percent\n",
        );
        for x in &self.terms {
            t += &format!(
                "{},{},{},{:.6},{:.3},{:.6},{:.3},{:.6},{:.3},{:.6},{:.3}\n",
                x.term,
                x.with,
                x.without,
                x.full_ms,
                x.full_percent,
                x.specialised_ms,
                x.specialised_percent,
                x.full_cpu_ms,
                x.full_cpu_percent,
                x.specialised_cpu_ms,
                x.specialised_cpu_percent
            );
        }
        put("term_costs.csv", t)?;
        let mut m = String::from("round,configuration,kernel,ms_per_step,cpu_ms_per_step\n");
        for (round, conf, kernel, ms, cpu) in &self.measurements {
            m += &format!("{round},{conf},{kernel},{ms:.6},{cpu:.6}\n");
        }
        put("measurements.csv", m)?;
        Ok(files)
    }
}
