//! Issue 12 §1 and §4 (acceleration level): acceleration limits as data (the TOML format, a
//! scenario's `[limits]`, limit overrides), the acceleration box without an acceleration
//! limit, and task-space control simulations that keep q̈ inside the box of the model's
//! limits (SNS with `method = "sns"`/`"osns"`, uniform scaling otherwise).

use nullspace::io::scenario;
use nullspace::model::limits::{LimitField, LimitOverrides};
use nullspace::redundancy::bounds::{JointLimitsView, ModelLimits, acceleration_box};
use nullspace::sim::constrained::{SimOutcome, SimResult};
use nullspace::sim::task_limits::LimitMode;

const SLIDER: &str = r#"format = "nullspace-model"
version = 1
name = "slider"
[[links]]
name = "base"
[[links]]
name = "cart"
mass = 1.0
[[joints]]
name = "rail"
type = "prismatic"
parent = "base"
child = "cart"
axis = [1, 0, 0]
limits = { lower = -1.0, upper = 1.0, velocity = 2.0, acceleration = "2*4" }
"#;

#[test]
fn toml_acceleration_limit_reaches_the_model_and_its_box_limits() {
    let model = nullspace::io::toml::parse(SLIDER, "slider.toml")
        .unwrap()
        .build()
        .unwrap();
    assert_eq!(model.joints()[0].limits.acceleration, 8.0);
    let limits = ModelLimits::from_model(&model);
    assert_eq!(limits.a_max.as_deref(), Some(&[8.0][..]));
    // the model written back as TOML keeps it
    let text = nullspace::io::toml::model_to_string(&model).unwrap();
    let again = nullspace::io::toml::parse(&text, "again.toml")
        .unwrap()
        .build()
        .unwrap();
    assert_eq!(again.joints()[0].limits.acceleration, 8.0);
    // a model without acceleration limits has none
    let panda = nullspace::builtin::load("panda").unwrap();
    assert!(ModelLimits::from_model(&panda).a_max.is_none());
    // a non-positive one is refused, naming the joint
    let bad = SLIDER.replace("\"2*4\"", "0.0");
    let err = nullspace::io::toml::parse(&bad, "bad.toml")
        .unwrap()
        .build()
        .unwrap_err()
        .to_string();
    assert!(
        err.contains("rail") && err.contains("acceleration"),
        "{err}"
    );
}

#[test]
fn limit_overrides_apply_in_order_and_refuse_bad_items() {
    let mut d = nullspace::builtin::description("panda")
        .unwrap()
        .description;
    LimitOverrides::parse_spec(
        "*.acc=10, panda_joint2.acc=5, panda_joint1.pos=-1:pi/4, panda_joint4.vel=1.5",
    )
    .unwrap()
    .apply(&mut d)
    .unwrap();
    let m = d.build().unwrap();
    let j = m.joints();
    assert_eq!(
        (j[0].limits.lower, j[0].limits.upper),
        (-1.0, std::f64::consts::FRAC_PI_4)
    );
    assert_eq!(
        (j[0].limits.acceleration, j[1].limits.acceleration),
        (10.0, 5.0)
    );
    assert_eq!(j[3].limits.velocity, 1.5);
    assert_eq!(j[2].limits.velocity, 2.175); // untouched
    let limits = ModelLimits::from_model(&m);
    assert_eq!(limits.a_max.as_ref().unwrap()[..3], [10.0, 5.0, 10.0]);

    let panda = || {
        nullspace::builtin::description("panda")
            .unwrap()
            .description
    };
    for (spec, needle) in [
        ("nope.acc=1", "unknown joint 'nope'"),
        ("panda_joint1.jerk=1", "unknown field 'jerk'"),
        ("panda_joint1.pos=1:-1", "above upper"),
        ("panda_joint1.acc=inf", "positive and finite"),
        ("panda_joint1.vel=-2", "positive and finite"),
        ("panda_joint1.acc=NaN", "positive and finite"),
        ("panda_joint1.pos=0", "LO:HI"),
        ("panda_joint1=3", "JOINT.FIELD=VALUE"),
        ("panda_joint1.acc=fast", "not a number"),
    ] {
        let err = LimitOverrides::parse_spec(spec)
            .and_then(|o| o.apply(&mut panda()))
            .unwrap_err()
            .to_string();
        assert!(err.contains(needle), "{spec}: {err}");
    }
    // a continuous joint has no position limit; `*` skips it
    let cont = r#"format = "nullspace-model"
version = 1
name = "wheel"
[[links]]
name = "base"
[[links]]
name = "wheel"
mass = 1.0
[[joints]]
name = "spin"
type = "continuous"
parent = "base"
child = "wheel"
"#;
    let mut d = nullspace::io::toml::parse(cont, "w.toml").unwrap();
    let err = LimitOverrides::parse_spec("spin.pos=-1:1")
        .unwrap()
        .apply(&mut d)
        .unwrap_err()
        .to_string();
    assert!(err.contains("continuous"), "{err}");
    LimitOverrides::parse_spec("*.pos=-1:1,*.acc=3")
        .unwrap()
        .apply(&mut d)
        .unwrap();
    let m = d.build().unwrap();
    assert_eq!(m.joints()[0].limits.upper, f64::INFINITY);
    assert_eq!(m.joints()[0].limits.acceleration, 3.0);
    // the table form, the value for every joint first
    let o = nullspace::io::limits::parse_toml(
        "acceleration = { \"*\" = 4, spin = 6 }\nvelocity = 2",
        "l.toml",
    )
    .unwrap();
    // velocity (every joint), then acceleration: every joint, then spin
    assert_eq!(o.items.len(), 3);
    assert_eq!(
        (o.items[1].joint.as_str(), o.items[1].field),
        ("*", LimitField::Acceleration(4.0))
    );
    assert_eq!(
        (o.items[2].joint.as_str(), o.items[2].field),
        ("spin", LimitField::Acceleration(6.0))
    );
    assert!(nullspace::io::limits::parse_toml("acceleration = \"x\"", "l.toml").is_err());
}

#[test]
fn planar_chain_joints_take_overrides() {
    let mut d = nullspace::builtin::description("rp-line")
        .unwrap()
        .description;
    assert!(d.planar.is_some());
    LimitOverrides::parse_spec("joint1.acc=3,joint2.pos=0:2")
        .unwrap()
        .apply(&mut d)
        .unwrap();
    let m = d.build().unwrap();
    assert_eq!(m.joints()[0].limits.acceleration, 3.0);
    assert_eq!(m.joints()[1].limits.upper, 2.0);
}

#[test]
fn box_without_acceleration_limit_is_the_position_and_velocity_box() {
    let inf = [f64::INFINITY];
    let l = JointLimitsView {
        q_min: &[-1.0],
        q_max: &[1.0],
        v_min: &[-2.0],
        v_max: &[2.0],
        a_max: Some(&inf),
    };
    let (mut lo, mut hi) = ([0.0], [0.0]);
    let t = 0.01;
    // 0.1 below the limit moving up at 1.5: q + q̇T + q̈T²/2 ≤ 1 and q̇ + q̈T ≤ 2
    acceleration_box(&l, &[0.9], &[1.5], t, &mut lo, &mut hi).unwrap();
    let by_position = 2.0 * (1.0 - 0.9 - 1.5 * t) / (t * t);
    let by_velocity = (2.0 - 1.5) / t;
    assert!(
        (hi[0] - by_position.min(by_velocity)).abs() < 1e-9,
        "{}",
        hi[0]
    );
    assert!((lo[0] - (-2.0 - 1.5) / t).abs() < 1e-9, "{}", lo[0]);
    assert!(lo[0].is_finite() && hi[0].is_finite());
    // with a finite A the braking bound is tighter
    let a = [10.0];
    let lf = JointLimitsView {
        a_max: Some(&a),
        ..l
    };
    let (mut lo2, mut hi2) = ([0.0], [0.0]);
    acceleration_box(&lf, &[0.9], &[1.5], t, &mut lo2, &mut hi2).unwrap();
    assert!(hi2[0] <= hi[0] && hi2[0] <= 10.0);
}

#[test]
fn scenario_limits_section_sets_the_acceleration_limits() {
    let text = panda_scenario("exact", "acceleration = { \"*\" = 15, panda_joint7 = 30 }");
    let sc = build(&text);
    let l = ModelLimits::from_model(&sc.model);
    let a = l.a_max.unwrap();
    assert_eq!((a[0], a[6]), (15.0, 30.0));
    let bad = panda_scenario("exact", "acceleration = { elbow = 15 }");
    let err = scenario::build(
        scenario::parse(&bad, "s.toml").unwrap(),
        "s.toml",
        None,
        &[],
    )
    .unwrap_err()
    .to_string();
    assert!(
        err.contains("[limits]") && err.contains("unknown joint 'elbow'"),
        "{err}"
    );
    let err = scenario::parse(&panda_scenario("exact", "jerk = 3"), "s.toml")
        .unwrap_err()
        .to_string();
    assert!(err.contains("jerk"), "{err}");
    let err = scenario::build(
        scenario::parse(&panda_scenario("qp", ""), "s.toml").unwrap(),
        "s.toml",
        None,
        &[],
    )
    .unwrap_err()
    .to_string();
    assert!(err.contains("sns or osns"), "{err}");
}

/// The panda reaching for a point straight above its base: the stretched arm needs the
/// elbow (panda_joint4, upper limit −0.0698) beyond its limit.
fn panda_scenario(method: &str, limits: &str) -> String {
    format!(
        r#"format = "nullspace-scenario"
version = 1
name = "panda-up"
model = "builtin:panda"
[model_options]
lock = {{ panda_finger_joint1 = 0.0 }}
[limits]
{limits}
[[tasks]]
name = "hand"
type = "position"
frame = "panda_hand"
target = [0.1, 0.0, 1.15]
gain = 5.0
[[tasks]]
name = "posture"
type = "joint"
target = [0.0, 0.3, 0.0, 0.4, 0.0, 1.6, 0.8]
gain = 2.0
[initial]
q = [0.0, -0.3, 0.0, -2.0, 0.0, 1.8, 0.8]
[solver]
method = "{method}"
[input]
type = "task"
[simulation]
integrator = "rk4"
dt = 0.004
duration = 2.4
sample_dt = 0.02
"#
    )
}

fn build(text: &str) -> scenario::Scenario {
    scenario::build(
        scenario::parse(text, "s.toml").unwrap(),
        "s.toml",
        None,
        &[],
    )
    .unwrap()
}

fn run(method: &str, limits: bool) -> (scenario::Scenario, SimResult) {
    let mut sc = build(&panda_scenario(method, "acceleration = 15"));
    sc.simulation.limits = limits;
    let r = nullspace::io::run::simulate(&sc, &mut |_| {}).unwrap();
    assert_eq!(r.summary.outcome, SimOutcome::Completed);
    (sc, r)
}

fn worst_over_upper(sc: &scenario::Scenario, r: &SimResult, j: usize) -> f64 {
    let upper = sc.model.joints()[j].limits.upper;
    r.samples
        .iter()
        .map(|s| s.q[j] - upper)
        .fold(f64::MIN, f64::max)
}

#[test]
fn task_space_control_keeps_the_elbow_inside_its_limit() {
    let elbow = 3;
    let (sc, free) = run("exact", false);
    assert!(free.task_limits.is_none());
    assert!(free.samples.iter().all(|s| s.scales.is_empty()));
    let over = worst_over_upper(&sc, &free, elbow);
    assert!(over > 0.05, "without limits the elbow goes {over} beyond");
    assert!(free.limits.iter().any(|v| v.joint == "panda_joint4"));

    for method in ["exact", "damped", "sns", "osns"] {
        let (sc, r) = run(method, true);
        let over = worst_over_upper(&sc, &r, elbow);
        assert!(over < 1e-6, "{method}: {over} beyond the limit");
        let l = r.task_limits.as_ref().unwrap();
        assert!(l.active > 0 && !l.intervals.is_empty(), "{method}: {l:?}");
        assert!(l.limiting[elbow] > 0, "{method}: the elbow limits: {l:?}");
        let uniform = matches!(method, "exact" | "damped");
        assert_eq!(l.mode == LimitMode::UniformScaling, uniform);
        let width = if uniform { 1 } else { 2 };
        for s in &r.samples {
            assert_eq!(s.scales.len(), width);
            assert!(
                s.scales.iter().all(|x| (0.0..=1.0).contains(x)),
                "{:?}",
                s.scales
            );
        }
        // velocities stay inside their limits too
        for s in &r.samples {
            for (j, joint) in sc.model.joints().iter().take(7).enumerate() {
                assert!(
                    s.v[j].abs() <= joint.limits.velocity + 1e-6,
                    "{method} t = {}",
                    s.t
                );
            }
        }
        if !uniform {
            // the hand (level 1) is served at full scale once the elbow rests at its limit
            let last = r.samples.last().unwrap();
            assert!(last.scales[0] > 0.99, "{method}: {:?}", last.scales);
        }
    }
}

#[test]
fn task_limits_track_where_they_acted() {
    let (_, r) = run("exact", true);
    let l = r.task_limits.unwrap();
    assert!(l.evaluations >= 4 * 600, "{}", l.evaluations);
    assert!(l.min_scale < 1.0 && l.min_scale >= 0.0);
    for (a, b) in &l.intervals {
        assert!(a <= b && *b <= 2.4 + 1e-9);
    }
    // the elbow reaches its limit after about a second: an interval starts there
    assert!(
        l.intervals.iter().any(|(a, _)| *a > 0.5),
        "{:?}",
        l.intervals
    );
    assert_eq!(l.coordinates[3], "panda_joint4");
}

/// The optimal SNS level in closed form (one degree of freedom left, `r = n − 1`): its scale
/// against a brute-force optimum over the vertices of the (s, t) polygon, with some joints
/// unbounded on one side, and the minimum-norm solution whenever it fits the box.
#[test]
fn one_freedom_levels_match_the_polygon_optimum_and_keep_the_minimum_norm_solution() {
    use nalgebra::{DMatrix, DVector};
    use nullspace::redundancy::sns::{SnsSolver, SnsVariant};
    let mut rng = nullspace::rng::SplitMix64::new(4242);
    let (n, m) = (7, 6);
    let (mut scaled, mut full) = (0, 0);
    for case in 0..200 {
        let j: Vec<f64> = (0..m * n).map(|_| rng.uniform(-2.0, 2.0)).collect();
        let size = if case % 2 == 0 { 6.0 } else { 0.3 };
        let dx: Vec<f64> = (0..m).map(|_| rng.uniform(-size, size)).collect();
        let mut lo: Vec<f64> = (0..n).map(|_| -rng.uniform(0.2, 2.0)).collect();
        let mut hi: Vec<f64> = (0..n).map(|_| rng.uniform(0.2, 2.0)).collect();
        if case % 3 == 0 {
            lo[case % n] = f64::NEG_INFINITY;
            hi[(case + 3) % n] = f64::INFINITY;
        }
        let jm = DMatrix::from_row_slice(m, n, &j);
        let a = jm.clone().pseudo_inverse(1e-12).unwrap() * DVector::from_column_slice(&dx);
        // the right singular vector of the zero singular value (n − m = 1)
        let z: Vec<f64> = {
            let full = nalgebra::linalg::SVD::new(
                DMatrix::from_fn(n, n, |r, c| if r < m { jm[(r, c)] } else { 0.0 }),
                false,
                true,
            );
            let vt = full.v_t.unwrap();
            let k = (0..n)
                .min_by(|x, y| full.singular_values[*x].total_cmp(&full.singular_values[*y]))
                .unwrap();
            (0..n).map(|c| vt[(k, c)]).collect()
        };
        // vertices of { lo ≤ s a + t z ≤ hi, 0 ≤ s ≤ 1 }
        let mut lines: Vec<(f64, f64, f64)> = vec![(1.0, 0.0, 0.0), (1.0, 0.0, 1.0)]; // s = c
        for k in 0..n {
            for b in [lo[k], hi[k]] {
                if b.is_finite() {
                    lines.push((a[k], z[k], b));
                }
            }
        }
        let feasible = |s: f64, t: f64| {
            (-1e-9..=1.0 + 1e-9).contains(&s)
                && (0..n).all(|k| {
                    let v = s * a[k] + t * z[k];
                    v >= lo[k] - 1e-9 && v <= hi[k] + 1e-9
                })
        };
        let mut best = f64::NEG_INFINITY;
        for p in 0..lines.len() {
            for q in p + 1..lines.len() {
                let ((a1, b1, c1), (a2, b2, c2)) = (lines[p], lines[q]);
                let det = a1 * b2 - a2 * b1;
                if det.abs() < 1e-14 {
                    continue;
                }
                let (s, t) = ((c1 * b2 - c2 * b1) / det, (a1 * c2 - a2 * c1) / det);
                if feasible(s, t) {
                    best = best.max(s);
                }
            }
        }
        let mut sns = SnsSolver::new(n, m, 1).unwrap();
        sns.set_bounds(&lo, &hi).unwrap();
        sns.push_level(&j, &dx).unwrap();
        let dq = sns.solve(SnsVariant::Optimal).unwrap().to_vec();
        let rep = sns.reports()[0];
        assert!(
            (rep.scale - best.min(1.0)).abs() < 1e-9,
            "case {case}: {} vs {best}",
            rep.scale
        );
        for k in 0..n {
            assert!(
                dq[k] >= lo[k] - 1e-12 && dq[k] <= hi[k] + 1e-12,
                "case {case}"
            );
        }
        let jq = &jm * DVector::from_column_slice(&dq);
        for r in 0..m {
            assert!(
                (jq[r] - rep.scale * dx[r]).abs() < 1e-9,
                "case {case}: direction kept"
            );
        }
        let fits = (0..n).all(|k| a[k] >= lo[k] && a[k] <= hi[k]);
        if fits {
            full += 1;
            let d = (0..n).map(|k| (dq[k] - a[k]).abs()).fold(0.0, f64::max);
            assert!(
                d < 1e-9,
                "case {case}: the pseudo-inverse solution fits, got {d} away"
            );
        } else if rep.scale < 1.0 {
            scaled += 1;
        }
    }
    assert!(
        scaled > 20 && full > 10,
        "{scaled} scaled, {full} unconstrained"
    );
}
