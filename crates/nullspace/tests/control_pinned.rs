//! The panda control step's τ (and q̈) at a few seeded random states, pinned against
//! `data/control_panda_tau.txt`, the values of the step before the tasks-phase rewrite of
//! issue 16 §2 (same results within 1e-12). Regenerate (only on purpose) with
//! `NULLSPACE_WRITE_CONTROL_FIXTURE=1 cargo test -p nullspace --test main control_pinned`.

use nullspace::control_example::panda;
use nullspace::rng::SplitMix64;

const FIXTURE: &str = concat!(
    env!("CARGO_MANIFEST_DIR"),
    "/tests/data/control_panda_tau.txt"
);

/// One line per state: the 7 entries of q̈, then the 7 of τ.
fn computed() -> Vec<Vec<f64>> {
    let (model, mut step) = panda().unwrap();
    let mut rng = SplitMix64::new(20261218);
    (0..8)
        .map(|_| {
            let q = model.random_configuration(&mut rng);
            let v: Vec<f64> = (0..7).map(|_| rng.uniform(-1.0, 1.0)).collect();
            let tau = step.step(&model, &q, &v).unwrap().to_vec();
            let mut row = step.qdd().to_vec();
            row.extend(tau);
            row
        })
        .collect()
}

#[test]
fn control_pinned_tau_matches_the_fixture() {
    let rows = computed();
    if std::env::var_os("NULLSPACE_WRITE_CONTROL_FIXTURE").is_some() {
        let text: String = rows
            .iter()
            .map(|r| {
                r.iter()
                    .map(|x| format!("{x:?}"))
                    .collect::<Vec<_>>()
                    .join(" ")
                    + "\n"
            })
            .collect();
        std::fs::write(FIXTURE, text).unwrap();
    }
    let text = std::fs::read_to_string(FIXTURE).unwrap();
    let want: Vec<Vec<f64>> = text
        .lines()
        .map(|l| l.split_whitespace().map(|x| x.parse().unwrap()).collect())
        .collect();
    assert_eq!(want.len(), rows.len());
    for (k, (w, g)) in want.iter().zip(&rows).enumerate() {
        assert_eq!(w.len(), 14);
        for (i, (a, b)) in w.iter().zip(g).enumerate() {
            assert!(
                (a - b).abs() <= 1e-12 * (1.0 + a.abs()),
                "state {k}, entry {i}: fixture {a}, now {b}"
            );
        }
    }
}
