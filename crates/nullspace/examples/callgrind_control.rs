//! Driver for instruction counts of the panda's control step (issue 16 §2) under callgrind:
//! `callgrind_control PHASE N` runs N calls of PHASE (`step`, `tasks`, `solve`, `rnea`, `fk`)
//! over 256 random states (seeded). Count N and 2N calls and take the difference, as
//! `scripts/callgrind-kernels.sh` does for the kernels:
//!
//! ```sh
//! cargo build --release -p nullspace --example callgrind_control
//! for n in 1000 2000; do valgrind --tool=callgrind --callgrind-out-file=/tmp/cg.$n \
//!   target/release/examples/callgrind_control step $n; done
//! ```

#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic, missing_docs)]

use nullspace::control_example::panda;
use nullspace::rng::SplitMix64;
use std::hint::black_box;

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let phase = args.get(1).map_or("step", String::as_str).to_string();
    let n: usize = args.get(2).and_then(|s| s.parse().ok()).unwrap_or(1000);
    let (model, step) = panda().unwrap();
    let mut rng = SplitMix64::new(1);
    let states: Vec<(Vec<f64>, Vec<f64>)> = (0..256)
        .map(|_| {
            let q = model.random_configuration(&mut rng);
            let v = (0..7).map(|_| rng.uniform(-1.0, 1.0)).collect();
            (q, v)
        })
        .collect();
    let mut steps: Vec<_> = states
        .iter()
        .map(|(q, v)| {
            let mut s = step.clone();
            s.step(&model, q, v).unwrap();
            s
        })
        .collect();
    let mut data = nullspace::Data::new(&model);
    for i in 0..n {
        let k = i % states.len();
        let (q, v) = &states[k];
        let s = &mut steps[k];
        match phase.as_str() {
            "step" => black_box(s.step(&model, q, v).unwrap()[0]),
            "tasks" => {
                s.evaluate_tasks(&model, q, v).unwrap();
                black_box(s.commands(0).unwrap()[0])
            }
            "solve" => black_box(s.solve().unwrap()[0]),
            "rnea" => black_box(s.inverse_dynamics(&model).unwrap()[0]),
            "fk" => {
                nullspace::kinematics::forward_kinematics(&model, &mut data, q).unwrap();
                0.0
            }
            other => panic!("unknown phase {other}: step, tasks, solve, rnea or fk"),
        };
    }
}
