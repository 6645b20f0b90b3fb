//! The `rnea_lanes` and `aba_lanes` lines: [`dynamics::lanes`] on blocks of
//! [`lanes::LANES`] consecutive samples, timed per STATE (one "call" is one state: a run of
//! n calls evaluates n / LANES blocks), so that the line compares with the single-state
//! `rnea` / `aba` lines and Pinocchio's. Models the lanes do not cover get no line.

use super::Case;
use nullspace::Model;
use nullspace::dynamics::lanes::{self, LANES, LanePlan};
use std::hint::black_box;
use std::time::Instant;

/// The lanes' cases; `states` holds `[q, v, a, τ]` per sample (nq = nv on a covered model).
pub(super) fn lanes_cases<'a>(
    m: &'a Model,
    states: &'a [Vec<f64>],
    selected: &dyn Fn(&str) -> bool,
    cases: &mut Vec<Case<'a>>,
) {
    let Ok(plan) = LanePlan::new(m) else {
        return;
    };
    let n = m.nq();
    // blocks of LANES samples, each input row-major (LANES × n)
    let blocks: Vec<[Vec<f64>; 4]> = states
        .chunks_exact(LANES)
        .map(|rows| {
            let part = |k: usize| -> Vec<f64> {
                rows.iter()
                    .flat_map(|x| x[k * n..(k + 1) * n].iter().copied())
                    .collect()
            };
            [part(0), part(1), part(2), part(3)]
        })
        .collect();
    if blocks.is_empty() {
        return;
    }
    for (name, aba) in [("rnea_lanes", false), ("aba_lanes", true)] {
        if !selected(name) {
            continue;
        }
        let plan = plan.clone();
        let mut ws = plan.workspace();
        let blocks = blocks.clone();
        let mut out = vec![0.0; LANES * n];
        let run = move |calls: u64| {
            let mut k = 0;
            let t0 = Instant::now();
            for _ in 0..calls.div_ceil(LANES as u64) {
                let [q, v, a, t] = black_box(&blocks[k]);
                let r = if aba {
                    lanes::aba(&plan, &mut ws, q, v, t, &mut out)
                } else {
                    lanes::rnea(&plan, &mut ws, q, v, a, &mut out)
                };
                let _ = black_box(r);
                k += 1;
                if k == blocks.len() {
                    k = 0;
                }
            }
            black_box(&out);
            t0.elapsed().as_secs_f64()
        };
        cases.push(Case {
            name,
            run: Box::new(run),
            calls: 1,
            per_call_ns: Vec::new(),
        });
    }
}
