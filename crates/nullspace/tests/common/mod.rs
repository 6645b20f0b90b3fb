//! Shared helpers: fixtures, comparisons, random models.

use nalgebra::DMatrix;
use nullspace::model::description::*;
use nullspace::rng::SplitMix64;
use nullspace::{Model, io};
use serde_json::Value;
use std::path::PathBuf;

pub fn data_path(name: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("tests/data")
        .join(name)
}

pub fn repo_path(rel: &str) -> String {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../..")
        .join(rel)
        .to_string_lossy()
        .into_owned()
}

pub fn fixture(name: &str) -> Value {
    let text = std::fs::read_to_string(data_path(name)).unwrap();
    serde_json::from_str(&text).unwrap()
}

pub fn vecf(v: &Value) -> Vec<f64> {
    v.as_array()
        .unwrap()
        .iter()
        .map(|x| x.as_f64().unwrap())
        .collect()
}

pub fn matf(v: &Value) -> DMatrix<f64> {
    let rows: Vec<Vec<f64>> = v.as_array().unwrap().iter().map(vecf).collect();
    let (r, c) = (rows.len(), rows[0].len());
    DMatrix::from_fn(r, c, |i, j| rows[i][j])
}

/// The model of a Pinocchio fixture entry: its URDF, locked joints and gravity.
pub fn model_for(entry: &Value) -> Model {
    let file = entry["urdf_file"]
        .as_str()
        .unwrap()
        .trim_start_matches("urdf/");
    let mut loaded = io::load_description(&repo_path(&format!("examples/urdf/{file}"))).unwrap();
    for l in entry["locked_joints"].as_array().unwrap() {
        loaded.description = loaded
            .description
            .clone()
            .lock(l["name"].as_str().unwrap(), l["value"].as_f64().unwrap());
    }
    let g = vecf(&entry["gravity"]);
    loaded.description = loaded.description.clone().gravity([g[0], g[1], g[2]]);
    loaded.build().unwrap()
}

/// Max absolute difference, with a readable failure.
#[track_caller]
pub fn assert_close(what: &str, got: &[f64], want: &[f64], tol: f64) {
    assert_eq!(got.len(), want.len(), "{what}: lengths differ");
    let err = got
        .iter()
        .zip(want)
        .map(|(a, b)| (a - b).abs())
        .fold(0.0, f64::max);
    assert!(
        err <= tol,
        "{what}: max |difference| {err:.3e} > {tol:.1e}\n got  {got:?}\n want {want:?}"
    );
}

#[track_caller]
pub fn assert_mat_close(what: &str, got: &DMatrix<f64>, want: &DMatrix<f64>, tol: f64) {
    assert_eq!(got.shape(), want.shape(), "{what}: shapes differ");
    let err = (got - want).amax();
    assert!(
        err <= tol,
        "{what}: max |difference| {err:.3e} > {tol:.1e}\n got  {got}\n want {want}"
    );
}

/// A random tree: `n` joints, each on a random earlier link (or the base), mixed revolute,
/// continuous and prismatic joints with general axes and offsets, random valid inertias, and
/// a frame with an offset on every link.
pub fn random_tree(n: usize, seed: u64) -> ModelDescription {
    let mut rng = SplitMix64::new(seed);
    let mut d =
        ModelDescription::new(format!("random_tree_{n}_{seed}")).link(LinkDescription::new("base"));
    for i in 1..=n {
        let parent = if i == 1 {
            "base".to_string()
        } else {
            let p = rng.below(i); // 0 = base, else link p
            if p == 0 {
                "base".to_string()
            } else {
                format!("l{p}")
            }
        };
        let kind = match rng.below(3) {
            0 => JointType::Prismatic,
            1 => JointType::Continuous,
            _ => JointType::Revolute,
        };
        // axes: half aligned with a coordinate axis (the fast path), half general
        let axis = if rng.below(2) == 0 {
            let mut a = [0.0; 3];
            a[rng.below(3)] = if rng.below(2) == 0 { 1.0 } else { -1.0 };
            a
        } else {
            [
                rng.uniform(-1.0, 1.0),
                rng.uniform(-1.0, 1.0),
                rng.uniform(-1.0, 1.0),
            ]
        };
        let xyz = [
            rng.uniform(-0.5, 0.5),
            rng.uniform(-0.5, 0.5),
            rng.uniform(-0.5, 0.5),
        ];
        let rpy = [
            rng.uniform(-3.0, 3.0),
            rng.uniform(-1.5, 1.5),
            rng.uniform(-3.0, 3.0),
        ];
        let mut j = JointDescription::new(format!("j{i}"), kind, parent, format!("l{i}"))
            .origin(xyz, rpy)
            .axis(axis);
        if kind == JointType::Revolute {
            j = j.position_limits(-2.5, 2.5);
        }
        d = d.joint(j);
        // a valid inertia: principal moments from a box, rotated
        let (a, b, c) = (
            rng.uniform(0.05, 0.5),
            rng.uniform(0.05, 0.5),
            rng.uniform(0.05, 0.5),
        );
        let m = rng.uniform(0.2, 3.0);
        let (ixx, iyy, izz) = (
            m * (b * b + c * c) / 12.0,
            m * (a * a + c * c) / 12.0,
            m * (a * a + b * b) / 12.0,
        );
        let mut link = LinkDescription::new(format!("l{i}")).inertial(
            m,
            [
                rng.uniform(-0.2, 0.2),
                rng.uniform(-0.2, 0.2),
                rng.uniform(-0.2, 0.2),
            ],
            [ixx, 0.0, 0.0, iyy, 0.0, izz],
        );
        link.inertia_rpy = Some(vec3([
            rng.uniform(-1.0, 1.0),
            rng.uniform(-1.0, 1.0),
            rng.uniform(-1.0, 1.0),
        ]));
        d = d.link(link);
        let mut f = FrameDescription::new(
            format!("f{i}"),
            format!("l{i}"),
            [
                rng.uniform(-0.3, 0.3),
                rng.uniform(-0.3, 0.3),
                rng.uniform(-0.3, 0.3),
            ],
        );
        f.rpy = Some(vec3([
            rng.uniform(-1.0, 1.0),
            rng.uniform(-1.0, 1.0),
            rng.uniform(-1.0, 1.0),
        ]));
        d = d.frame(f);
        // a fixed child now and then, to exercise merging
        if rng.below(3) == 0 {
            d = d
                .joint(
                    JointDescription::new(
                        format!("fix{i}"),
                        JointType::Fixed,
                        format!("l{i}"),
                        format!("l{i}_fixed"),
                    )
                    .origin([0.1, -0.2, 0.05], [0.3, 0.2, -0.1]),
                )
                .link(LinkDescription::new(format!("l{i}_fixed")).inertial(
                    0.3,
                    [0.0, 0.05, 0.0],
                    [1e-3, 0.0, 0.0, 1e-3, 0.0, 1e-3],
                ));
        }
    }
    d
}

/// The exam's RP robot with the parameters of a `seed_ex2_rp_constrained.json` parameter set.
pub fn rp_line_with(params: &Value) -> nullspace::Model {
    let mut d = nullspace::builtin::description("rp-line").unwrap();
    for name in ["I1", "I2", "m2", "d", "k"] {
        d.description
            .set_parameter(name, params[name].as_f64().unwrap())
            .unwrap();
    }
    d.build().unwrap()
}
