//! A fixed-count driver for instruction counting of the SIMD lanes (`dynamics::lanes`)
//! against the single-state kernels: `N` states (random, cycling through 64) through one
//! kernel; `valgrind --tool=callgrind` on N and 2N gives the instructions per STATE from the
//! difference (`scripts/callgrind-lanes.sh`).
//!
//! Run: `cargo run --release -p nullspace --example callgrind_lanes KERNEL MODEL N`, KERNEL one
//! of `rnea aba rnea_lanes aba_lanes`, MODEL a URDF, a TOML file, `builtin:NAME`, or `panda7`
//! (the built-in panda with its fingers locked).
use nullspace::dynamics::{self, lanes};
use nullspace::rng::SplitMix64;
use nullspace::{Data, Model};
use std::hint::black_box;

fn load(model: &str) -> Result<Model, Box<dyn std::error::Error>> {
    if model == "panda7" {
        let d = nullspace::builtin::description("panda")?.description;
        return Ok(d
            .lock("panda_finger_joint1", 0.0)
            .lock("panda_finger_joint2", 0.0)
            .build()?);
    }
    Ok(nullspace::io::load_description(model)?
        .description
        .build()?)
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let [kernel, model, n] = args.as_slice() else {
        return Err("usage: callgrind_lanes rnea|aba|rnea_lanes|aba_lanes MODEL N".into());
    };
    let n: usize = n.parse()?;
    let m = load(model)?;
    let nq = m.nq();
    let mut rng = SplitMix64::new(1);
    let block = 64;
    let q: Vec<f64> = (0..block)
        .flat_map(|_| m.random_configuration(&mut rng))
        .collect();
    let v: Vec<f64> = (0..block * nq).map(|_| rng.uniform(-1.0, 1.0)).collect();
    let t: Vec<f64> = (0..block * nq).map(|_| rng.uniform(-10.0, 10.0)).collect();
    let mut out = vec![0.0; block * nq];
    let mut data = Data::new(&m);
    let plan = lanes::LanePlan::new(&m)?;
    let mut ws = plan.workspace();
    let w = lanes::LANES * nq;
    let mut done = 0;
    while done < n {
        match kernel.as_str() {
            "rnea_lanes" | "aba_lanes" => {
                let k = (done % block) / lanes::LANES;
                let r = k * w..(k + 1) * w;
                let (q, v, t, o) = (&q[r.clone()], &v[r.clone()], &t[r.clone()], &mut out[r]);
                if kernel == "aba_lanes" {
                    lanes::aba(&plan, &mut ws, black_box(q), v, t, o)?;
                } else {
                    lanes::rnea(&plan, &mut ws, black_box(q), v, t, o)?;
                }
                done += lanes::LANES;
            }
            "rnea" | "aba" => {
                let k = done % block;
                let r = k * nq..(k + 1) * nq;
                let (q, v, t) = (&q[r.clone()], &v[r.clone()], &t[r]);
                let x = if kernel == "aba" {
                    dynamics::aba(&m, &mut data, black_box(q), v, t)?
                } else {
                    dynamics::rnea(&m, &mut data, black_box(q), v, t)?
                };
                black_box(x);
                done += 1;
            }
            other => return Err(format!("unknown kernel '{other}'").into()),
        }
    }
    black_box(&out);
    Ok(())
}
