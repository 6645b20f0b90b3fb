//! `nullspace singularities SCENARIO --sweep q1,q2`: samples a 2-D slice of configuration
//! space and computes, at every point, σ_min of every task, of every projected level
//! `J_k P_{k−1}`, and of the extended Jacobian J_E, and classifies it with the library's
//! [`singularity::analyze`] (the classes of `analyze`): regular, task or algorithmic singular,
//! or near singular — a condition number above 1/ρ (ρ = `--threshold`, default
//! [`MAP_RATIO`]), near a task singularity (a task, or level 1) or near an algorithmic one (a
//! lower level). Writes `singularities.csv` and a map, `singularities.svg`, of these
//! neighbourhoods. Runs in parallel.

use crate::artifacts::singularity_map::{MAP_RATIO, base_configuration, sweep};
use crate::scenario_args::{ScenarioArgs, parse_list};
use crate::{Failure, Outcome};
use anyhow::Context;
use anyhow::anyhow;
use nullspace::io::scenario::coordinate_index;
use std::path::PathBuf;
use std::process::ExitCode;

/// Arguments of `singularities`.
#[derive(clap::Args)]
#[command(
    after_help = "Examples:\n  nullspace singularities builtin:ex1 --sweep q2,q3 --fix q1=0.3\n  nullspace singularities builtin:ex1 --sweep q1,q2 --grid 61 --out map"
)]
pub struct Args {
    #[command(flatten)]
    scenario: ScenarioArgs,
    /// The two swept coordinates (names, or q1, q2, … 1-based).
    #[arg(long, value_name = "QA,QB")]
    sweep: String,
    /// Values of the other coordinates (default: the scenario's initial q). Repeat or separate
    /// with commas.
    #[arg(long, value_name = "NAME=VALUE", allow_hyphen_values = true)]
    fix: Vec<String>,
    /// Samples per axis.
    #[arg(long, default_value_t = 121)]
    grid: usize,
    /// Range of both swept coordinates.
    #[arg(
        long,
        value_name = "LO,HI",
        allow_hyphen_values = true,
        default_value = "-3.141592653589793,3.141592653589793"
    )]
    range: String,
    /// ρ: a point whose condition number (of a task, or σ_max(J_k)/σ_min(J_k P_{k−1}) of a
    /// level) exceeds 1/ρ is marked near singular (default 0.05: κ > 20).
    #[arg(long)]
    threshold: Option<f64>,
    /// Output folder.
    #[arg(long, default_value = "nullspace-singularities")]
    out: PathBuf,
}

pub fn run(args: Args) -> Outcome {
    let result = (|| -> anyhow::Result<Vec<PathBuf>> {
        let sc = args.scenario.load()?;
        let names: Vec<&str> = args.sweep.split(',').map(str::trim).collect();
        if names.len() != 2 {
            return Err(anyhow!(
                "--sweep '{}': give two coordinates, e.g. q1,q2",
                args.sweep
            ));
        }
        let axes = [
            coordinate_index(&sc.model, names[0])?,
            coordinate_index(&sc.model, names[1])?,
        ];
        if axes[0] == axes[1] {
            return Err(anyhow!("--sweep: the two coordinates must differ"));
        }
        if args.grid < 2 || args.grid > 2000 {
            return Err(anyhow!(
                "--grid {}: between 2 and 2000 samples per axis",
                args.grid
            ));
        }
        let r = parse_list("--range", &args.range)?;
        if r.len() != 2 || r[1] <= r[0] {
            return Err(anyhow!(
                "--range '{}': expected LO,HI with LO < HI",
                args.range
            ));
        }
        let threshold = args.threshold.unwrap_or(MAP_RATIO);
        if !(threshold > 0.0 && threshold < 1.0) {
            return Err(anyhow!("--threshold {threshold}: a ratio in (0, 1)"));
        }
        let base = base_configuration(&sc, &args.fix)?;
        let s = sweep(
            &sc,
            axes,
            &base,
            [(r[0], r[1]); 2],
            args.grid,
            threshold,
            true,
        )?;
        let fixed: Vec<String> = (0..sc.model.nq())
            .filter(|i| !axes.contains(i))
            .map(|i| format!("{} = {:.4}", sc.model.coordinate_names()[i], base[i]))
            .collect();
        let csv = s.csv(&sc, sc.stack()?);
        let svg = s.svg(&sc, &fixed.join(", "));
        std::fs::create_dir_all(&args.out)
            .with_context(|| format!("--out {}", args.out.display()))?;
        let (pc, ps) = (
            args.out.join("singularities.csv"),
            args.out.join("singularities.svg"),
        );
        crate::write_file(&pc, &csv)?;
        crate::write_file(&ps, &svg)?;
        Ok(vec![pc, ps])
    })();
    let files = result.map_err(Failure::input)?;
    for f in files {
        println!("wrote {}", f.display());
    }
    Ok(ExitCode::SUCCESS)
}
