//! Session 6, Python part: the batch functions' one-thread path (`threads = Some(1)`), which
//! runs on the calling thread with no pool (a pool made per call cost 60–90 µs, more than a
//! hundred states of the kernel).

use std::sync::Mutex;
use std::thread::{self, ThreadId};

use nullspace::{Data, ErrorKind, batch, builtin, dynamics};

#[test]
fn a_batch_on_one_thread_runs_on_the_calling_thread() {
    let model = builtin::load("ur5").unwrap();
    let seen: Mutex<Vec<ThreadId>> = Mutex::new(Vec::new());
    let mut out = vec![0.0; 5];
    batch::map_rows(&model, 5, &mut out, 1, Some(1), |_, _, i, row| {
        seen.lock().unwrap().push(thread::current().id());
        row[0] = i as f64;
        Ok(())
    })
    .unwrap();
    let seen = seen.into_inner().unwrap();
    assert_eq!(seen.len(), 5);
    assert!(seen.iter().all(|t| *t == thread::current().id()));
    assert_eq!(out, [0.0, 1.0, 2.0, 3.0, 4.0]);
}

#[test]
fn one_thread_gives_the_single_state_calls_and_names_the_failing_state() {
    let model = builtin::load("ur5").unwrap();
    let n = 40;
    let q: Vec<f64> = (0..n * 6).map(|i| (i as f64 * 0.37).sin()).collect();
    let v: Vec<f64> = (0..n * 6).map(|i| (i as f64 * 0.11).cos()).collect();
    let a = vec![0.2; n * 6];
    let (mut one, mut two) = (vec![0.0; n * 6], vec![0.0; n * 6]);
    batch::rnea(&model, &q, &v, &a, &mut one, Some(1)).unwrap();
    batch::rnea(&model, &q, &v, &a, &mut two, Some(2)).unwrap();
    assert_eq!(one, two);
    let mut data = Data::new(&model);
    let i = 17;
    let tau = dynamics::rnea(
        &model,
        &mut data,
        &q[6 * i..6 * i + 6],
        &v[6 * i..6 * i + 6],
        &a[6 * i..6 * i + 6],
    )
    .unwrap();
    assert_eq!(&one[6 * i..6 * i + 6], tau);
    // a bad state, also when nothing is written (width 0): every row is evaluated
    let mut bad = q.clone();
    bad[6 * 23 + 2] = f64::NAN;
    let e = batch::rnea(&model, &bad, &v, &a, &mut one, Some(1)).unwrap_err();
    assert_eq!(e.kind(), ErrorKind::Argument);
    assert!(e.to_string().contains("state 23"), "{e}");
    let e = batch::map_rows(&model, n, &mut [], 0, Some(1), |m, d, i, _| {
        dynamics::gravity_torque(m, d, &bad[6 * i..6 * i + 6]).map(|_| ())
    })
    .unwrap_err();
    assert!(e.to_string().contains("state 23"), "{e}");
}
