//! The kernels `bench` times: one list, [`KERNELS`], in the order they are printed. `bench`
//! runs (and orders) its cases by it, checks `--only` against it, and prints it in
//! `bench --help`; the CLI tests read it from there.

/// Every kernel of the kinematics suite: (name, what one call does), in the order `bench`
/// prints them. The priority lines solve, per sample, the stack J1 (3×nv: the position rows
/// of the frame's Jacobian), J2 (1×nv: the z row of the position Jacobian of the middle body,
/// "the elbow") with random v1, v2 (the Pinocchio harness's `tp2_cod_fixed` does this work on
/// random 3×7 and 1×7 matrices); `constrained_fd_full` is the harness's line of that name.
pub const KERNELS: &[(&str, &str)] = &[
    ("fk", "placements of every joint"),
    ("fk_frames", "`fk` plus the placements of every frame"),
    ("jacobians", "`fk` plus every joint's Jacobian column"),
    (
        "frame_jacobian",
        "`jacobians` plus the 6×nv LOCAL_WORLD_ALIGNED Jacobian of one frame",
    ),
    ("rnea", "`dynamics::rnea(q, v, a)`"),
    (
        "crba",
        "`dynamics::crba(q)`, BOTH triangles (Pinocchio's `crba` fills the upper one)",
    ),
    ("nle", "`dynamics::nonlinear_effects(q, v)`"),
    ("gravity", "`dynamics::gravity_torque(q)`"),
    ("aba", "`dynamics::aba(q, v, τ)`"),
    (
        "rnea_lanes",
        "`dynamics::lanes::rnea` on blocks of LANES (4; 8 with AVX-512) states: ns PER STATE (fixed-base 1-DoF models with q = θ only)",
    ),
    (
        "aba_lanes",
        "`dynamics::lanes::aba`, as `rnea_lanes`: ns PER STATE",
    ),
    (
        "minv",
        "`dynamics::minverse(q)`, both triangles (the upper one computed, then copied)",
    ),
    (
        "coriolis_matrix",
        "`dynamics::coriolis_matrix(q, v)` (Pinocchio's harness has no such line)",
    ),
    (
        "constrained_fd_full",
        "q̈, λ from (q, q̇, τ), one frame held: J, Ȧq̇, B, n, the KKT solve (any root)",
    ),
    (
        "priority_2task",
        "q̇ by the exact priority solver: J1 (frame position, 3×nv), J2 (elbow z)",
    ),
    (
        "priority_3task",
        "`priority_2task` plus an nv-D joint posture task at the lowest level",
    ),
];

/// Where `name` stands in [`KERNELS`] (`None`: not a kernel).
pub fn position(name: &str) -> Option<usize> {
    KERNELS.iter().position(|(k, _)| *k == name)
}

/// The names of [`KERNELS`], comma-separated.
pub fn names() -> String {
    KERNELS
        .iter()
        .map(|(k, _)| *k)
        .collect::<Vec<_>>()
        .join(", ")
}

/// `bench --help`'s text after the options: `examples`, then the kernels, one a line
/// (`  NAME  what one call does`), under the heading `Kernels`.
pub fn long_help(examples: &str) -> String {
    let width = KERNELS.iter().map(|(k, _)| k.len()).max().unwrap_or(0);
    let mut s = format!("{examples}\n\nKernels (in the order printed; select with --only):\n");
    for (k, what) in KERNELS {
        s.push_str(&format!("  {k:width$}  {what}\n"));
    }
    s
}
