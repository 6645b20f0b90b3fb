//! The passes of [`Derivation::new`]: tasks (their maps, Jacobians, the levels, the
//! determinants and the projected Jacobians), dynamics, constraints, the notes for groups that
//! give nothing, and the simplification of every quantity. Each pass adds quantities to one
//! [`Passes`] value; `check` (in the parent) then compares them with the numeric algorithms.

use super::*;

/// The state the passes share.
pub(super) struct Passes<'a> {
    pub(super) scenario: &'a Scenario,
    pub(super) w: What,
    pub(super) symbols: Symbols,
    pub(super) chain: Chain,
    pub(super) quantities: Vec<Quantity>,
    pub(super) notes: Vec<String>,
    pub(super) gamma_labels: Vec<String>,
    pub(super) h_labels: Vec<String>,
    pub(super) shown: std::collections::BTreeMap<String, Shown>,
}

impl Passes<'_> {
    fn push(
        &mut self,
        name: String,
        title: String,
        group: &'static str,
        value: Fraction,
        numeric: Numeric,
    ) {
        self.quantities.push(Quantity {
            name,
            title,
            group,
            value,
            entries: Vec::new(),
            labels: Vec::new(),
            denominator: None,
            check: None,
            numeric,
            square_bases: Vec::new(),
        });
    }

    /// Tasks: per task f and J; the levels over one denominator; det J_E, the tasks'
    /// singularity measures and the projected Jacobians.
    pub(super) fn derive_tasks(&mut self) -> Result<()> {
        let (scenario, w) = (self.scenario, self.w);
        let model = &scenario.model;
        let nq = model.nq();
        let _ = (w, nq);
        let Some(stack) = &scenario.stack else {
            return Ok(());
        };
        // per task: J = numerator / denominator (the denominator is 1 but for a centre of mass
        // whose total mass depends on parameters)
        let mut jacobians: Vec<(Matrix, Poly)> = Vec::new();
        for (ti, task) in stack.tasks().iter().enumerate() {
            let file = scenario.file.tasks.iter().find(|t| t.name == task.name);
            let n = ti + 1;
            let (f, j, describe, den) = self.task_map(task, file)?;
            if w.jacobians {
                if let Some(f) = f {
                    self.push(
                        format!("f{n}"),
                        format!("task '{}': {describe}", task.name),
                        "jacobians",
                        Fraction {
                            numerator: Matrix::column(f),
                            denominator: den.clone(),
                        },
                        Numeric::TaskValue(ti),
                    );
                }
                self.push(
                    format!("J{n}"),
                    format!("Jacobian of task '{}', ∂f{n}/∂q", task.name),
                    "jacobians",
                    Fraction {
                        numerator: j.clone(),
                        denominator: den.clone(),
                    },
                    Numeric::TaskJacobian(ti),
                );
            }
            jacobians.push((j, den));
        }
        let (levels, level_dens) = self.levels(&jacobians)?;
        if w.det {
            self.det_je(&levels, &level_dens)?;
            self.task_dets(&jacobians)?;
        }
        if w.projected {
            self.projected(&levels, &level_dens)?;
        }
        Ok(())
    }

    /// One task's map f (None for a rotation), its Jacobian, a description and the
    /// denominator of its rows.
    fn task_map(
        &mut self,
        task: &crate::tasks::Task,
        file: Option<&crate::io::scenario::TaskEntry>,
    ) -> Result<(Option<Vec<Poly>>, Matrix, String, Poly)> {
        let (scenario, w) = (self.scenario, self.w);
        let model = &scenario.model;
        let nq = model.nq();
        let _ = (w, nq);
        let n = 1 + scenario
            .stack
            .as_ref()
            .and_then(|s| s.task_index(&task.name).ok())
            .unwrap_or(0);
        let mut den = Poly::constant(1.0);
        let (f, j, describe): (Option<Vec<Poly>>, Matrix, String) = match &task.kind {
            TaskKind::Position {
                frame, components, ..
            } => {
                let fname = &model.frames()[frame.0].name;
                let point = vec3(
                    &file.and_then(|f| f.kind.point().cloned()),
                    &mut self.symbols,
                    &|| format!("task '{}' point", task.name),
                )?;
                let p = self.chain.point(fname, &point)?;
                let f: Vec<Poly> = components.iter().map(|&c| p[c].clone()).collect();
                let j = self.chain.jacobian(&f, &self.symbols);
                let comps: String = components.iter().map(|&c| ['x', 'y', 'z'][c]).collect();
                (Some(f), j, format!("position {comps} of frame '{fname}'"))
            }
            TaskKind::Orientation { frame } | TaskKind::Pose { frame } => {
                let fname = &model.frames()[frame.0].name;
                let pose = matches!(task.kind, TaskKind::Pose { .. });
                self.rotation_map(task, fname, pose, n)?
            }
            TaskKind::Joint { coordinates } => {
                let f: Vec<Poly> = coordinates
                    .iter()
                    .map(|&i| Poly::atom(Atom::Coordinate(i)))
                    .collect();
                let j = self.chain.jacobian(&f, &self.symbols);
                (Some(f), j, "coordinates".to_string())
            }
            TaskKind::CenterOfMass { components } => {
                let (f, d) = self.center_of_mass_map(task, components)?;
                den = d;
                let j = self.chain.jacobian(&f, &self.symbols);
                (Some(f), j, "centre of mass".to_string())
            }
            TaskKind::Linear { matrix } => {
                let f: Vec<Poly> = (0..matrix.nrows())
                    .map(|r| {
                        (0..nq).fold(Poly::zero(), |acc, k| {
                            acc.add(&Poly::atom(Atom::Coordinate(k)).scale(matrix[(r, k)]))
                        })
                    })
                    .collect();
                let j = self.chain.jacobian(&f, &self.symbols);
                (Some(f), j, "linear map A q".to_string())
            }
            TaskKind::Feature(spec) => {
                let what = format!("task '{}'", task.name);
                let names = &model.coordinates().names;
                let (f, d) = feature_rows(spec, &self.chain, &mut self.symbols, names, &what)?;
                den = d;
                let j = self.chain.jacobian(&f, &self.symbols);
                (Some(f), j, spec.type_name().replace('_', " "))
            }
        };
        Ok((f, j, describe, den))
    }

    /// An orientation or pose task's map: no f (log R is not a polynomial), its Jacobian
    /// (angular rows, below the position rows for a pose) and a description; with
    /// `jacobians`, also the frame's world rotation R.
    fn rotation_map(
        &mut self,
        task: &crate::tasks::Task,
        fname: &str,
        pose: bool,
        n: usize,
    ) -> Result<(Option<Vec<Poly>>, Matrix, String)> {
        let w = self.w;
        let jw = self.chain.angular_jacobian(fname)?;
        let j = if pose {
            let zero = [Poly::zero(), Poly::zero(), Poly::zero()];
            let p = self.chain.point(fname, &zero)?;
            self.chain.jacobian(&p, &self.symbols).stack(&jw)
        } else {
            jw
        };
        if w.jacobians {
            self.notes.push(format!(
                "task '{}': f = log R is not a polynomial; its world rotation R is given instead, and J (angular rows ω = Jω q̇)",
                task.name
            ));
            let r = self.chain.rotation(fname)?;
            let m = Matrix {
                rows: 3,
                cols: 3,
                entries: r.iter().flatten().cloned().collect(),
            };
            self.push(
                format!("R{n}"),
                format!("world rotation of frame '{fname}' (task '{}')", task.name),
                "jacobians",
                Fraction::polynomial(m),
                Numeric::None,
            );
        }
        Ok((
            None,
            j,
            format!(
                "{} of frame '{fname}'",
                if pose { "pose" } else { "orientation" }
            ),
        ))
    }

    /// A centre-of-mass task's rows and their denominator: the mass moments over the total
    /// mass (divided through when the mass is a number, else the denominator).
    fn center_of_mass_map(
        &mut self,
        task: &crate::tasks::Task,
        components: &[usize],
    ) -> Result<(Vec<Poly>, Poly)> {
        let (moment, total) = self.chain.center_of_mass(&self.symbols)?;
        match total.as_constant() {
            Some(m) if m > 0.0 => Ok((
                components
                    .iter()
                    .map(|&c| moment[c].scale(1.0 / m))
                    .collect(),
                Poly::constant(1.0),
            )),
            Some(_) => Err(Error::InvalidArgument {
                what: format!("task '{}'", task.name),
                message: "the robot has no mass: its centre of mass is undefined".into(),
            }),
            None => {
                // c = Σ m p_c / M with M a sum of mass parameters
                let f = components.iter().map(|&c| moment[c].clone()).collect();
                Ok((f, total))
            }
        }
    }

    /// The levels' Jacobians, each over one denominator.
    fn levels(&mut self, jacobians: &[(Matrix, Poly)]) -> Result<(Vec<Matrix>, Vec<Poly>)> {
        let (scenario, w) = (self.scenario, self.w);
        let model = &scenario.model;
        let nq = model.nq();
        let _ = (w, nq);
        let Some(stack) = &scenario.stack else {
            return Ok((Vec::new(), Vec::new()));
        };
        // per level: rows over one denominator (each task's rows times the other tasks'
        // denominators)
        let mut levels: Vec<Matrix> = Vec::new();
        let mut level_dens: Vec<Poly> = Vec::new();
        for l in stack.levels() {
            let what = "the levels' Jacobians";
            let mut den = Poly::constant(1.0);
            for &t in l {
                den = den.mul_checked(&jacobians[t].1, &self.symbols, what)?;
            }
            let mut rows: Option<Matrix> = None;
            for &t in l {
                let mut others = Poly::constant(1.0);
                for &u in l.iter().filter(|&&u| u != t) {
                    others = others.mul_checked(&jacobians[u].1, &self.symbols, what)?;
                }
                let part = jacobians[t].0.scale(&others, &self.symbols, what)?;
                rows = Some(match rows {
                    None => part,
                    Some(r) => r.stack(&part),
                });
            }
            levels.push(rows.unwrap_or_else(|| Matrix::zeros(0, nq)));
            level_dens.push(den);
        }
        Ok((levels, level_dens))
    }

    /// det J_E of every task stacked, when square.
    fn det_je(&mut self, levels: &[Matrix], level_dens: &[Poly]) -> Result<()> {
        let (scenario, w) = (self.scenario, self.w);
        let model = &scenario.model;
        let nq = model.nq();
        let _ = (w, nq);
        let je = levels
            .iter()
            .skip(1)
            .fold(levels[0].clone(), |a, l| a.stack(l));
        if je.rows == nq {
            let d = rounding_to_zero(je.det(&self.symbols, "det J_E")?, row_scale(&je, 1));
            // every row of a level carries its denominator
            let mut den = Poly::constant(1.0);
            for (l, ld) in levels.iter().zip(level_dens) {
                for _ in 0..l.rows {
                    den = den.mul_checked(ld, &self.symbols, "det J_E")?;
                }
            }
            self.push(
                "det J_E".into(),
                "determinant of the extended Jacobian (every task stacked)".into(),
                "det",
                Fraction {
                    numerator: Matrix::column(vec![d]),
                    denominator: den,
                },
                Numeric::DetJe,
            );
        } else {
            self.notes.push(format!(
                "det J_E: the stacked tasks have {} rows for {nq} coordinates (not square)",
                je.rows
            ));
        }
        Ok(())
    }

    /// Each task's determinant (square) or Gram determinant.
    fn task_dets(&mut self, jacobians: &[(Matrix, Poly)]) -> Result<()> {
        let (scenario, w) = (self.scenario, self.w);
        let model = &scenario.model;
        let nq = model.nq();
        let _ = (w, nq);
        let Some(stack) = &scenario.stack else {
            return Ok(());
        };
        let tasks = stack.tasks();
        for (ti, (j, den)) in jacobians.iter().enumerate() {
            let n = ti + 1;
            let what = "a task's singularity measure";
            let square_alone = j.rows == nq && tasks.len() == 1;
            if j.rows == 0 || j.rows > nq || square_alone {
                continue;
            }
            if j.rows == nq {
                let d = rounding_to_zero(j.det(&self.symbols, what)?, row_scale(j, 1));
                let mut dd = Poly::constant(1.0);
                for _ in 0..j.rows {
                    dd = dd.mul_checked(den, &self.symbols, what)?;
                }
                self.push(
                    format!("det J{n}"),
                    format!(
                        "task '{}' (square): zero exactly at its singularities",
                        tasks[ti].name
                    ),
                    "det",
                    Fraction {
                        numerator: Matrix::column(vec![d]),
                        denominator: dd,
                    },
                    Numeric::TaskDet(ti),
                );
                continue;
            }
            let Some(minors) = maximal_minors(j, &self.symbols, what)? else {
                self.notes.push(format!(
                    "det(J{n} J{n}ᵀ): {} minors of J{n} are too many to list",
                    binomial(nq, j.rows)
                ));
                continue;
            };
            let mut gram = Poly::zero();
            for m in &minors {
                gram = gram.add(&m.mul_checked(m, &self.symbols, what)?);
            }
            let mut dd = Poly::constant(1.0);
            for _ in 0..2 * j.rows {
                dd = dd.mul_checked(den, &self.symbols, what)?;
            }
            self.push(
                format!("det(J{n} J{n}ᵀ)"),
                if j.rows == 1 {
                    format!(
                        "task '{}': its entries squared, zero exactly at its singularities",
                        tasks[ti].name
                    )
                } else {
                    format!(
                        "task '{}': its {r}×{r} minors squared (Cauchy–Binet), zero exactly at its singularities",
                        tasks[ti].name,
                        r = j.rows
                    )
                },
                "det",
                Fraction {
                    numerator: Matrix::column(vec![gram]),
                    denominator: dd,
                },
                Numeric::TaskGram(ti),
            );
            let kept: Vec<Poly> = minors.into_iter().filter(|m| !m.is_zero()).collect();
            if !kept.is_empty() {
                self.shown
                    .entry(format!("det(J{n} J{n}ᵀ)"))
                    .or_default()
                    .squares = Some(kept);
            }
        }
        Ok(())
    }

    /// Each level projected into the null space of the levels above.
    fn projected(&mut self, levels: &[Matrix], level_dens: &[Poly]) -> Result<()> {
        let (scenario, w) = (self.scenario, self.w);
        let model = &scenario.model;
        let nq = model.nq();
        let _ = (w, nq);
        for k in 1..levels.len() {
            let ja = levels[..k]
                .iter()
                .skip(1)
                .fold(levels[0].clone(), |a, l| a.stack(l));
            if ja.rows > 4 {
                self.notes.push(format!(
                    "J{} P{}: the higher levels have {} rows; the symbolic projector is limited to 4",
                    k + 1,
                    k,
                    ja.rows
                ));
                continue;
            }
            let what = "the projected Jacobian";
            let jat = ja.transpose();
            let g = ja.mul(&jat, &self.symbols, what)?;
            let det = rounding_to_zero(g.det(&self.symbols, what)?, row_scale(&ja, 2));
            if det.is_zero() {
                self.notes.push(format!(
                    "J{}P{k}: the higher levels are rank-deficient at every configuration (det J_A J_Aᵀ = 0)",
                    k + 1
                ));
                continue;
            }
            let adj = g.adjugate(&self.symbols, what)?;
            let jk = &levels[k];
            let lhs = jk.scale(&det, &self.symbols, what)?;
            let rhs = jk
                .mul(&jat, &self.symbols, what)?
                .mul(&adj, &self.symbols, what)?
                .mul(&ja, &self.symbols, what)?;
            let minus = Poly::constant(-1.0);
            let num = lhs.add(&rhs.scale(&minus, &self.symbols, what)?);
            // the projector depends only on the higher levels' row space, so their
            // denominators drop out; level k keeps its own
            // det G = Σ (maximal minors of J_A)² (Cauchy–Binet), shown that way when
            // level k has no denominator of its own
            let den_squares = match level_dens[k].as_constant() {
                Some(1.0) => maximal_minors(&ja, &self.symbols, what)?.unwrap_or_default(),
                _ => Vec::new(),
            };
            let name = format!("J{}P{}", k + 1, k);
            // a null space of dimension one (J_A has nq − 1 rows): P = n nᵀ / |n|²
            // with n the generalized cross product of J_A's rows,
            // n_j = (−1)^j · (the minor without column j), so that
            // J_k P = (J_k n) nᵀ / |n|², shown as those products. The minors are in
            // lexicographic order of their columns: the one without column j is
            // minor nq − 1 − j.
            let cross_form = ja.rows + 1 == nq && !den_squares.is_empty();
            if cross_form {
                let n: Vec<Poly> = (0..nq)
                    .map(|j| {
                        let minor = den_squares[nq - 1 - j].clone();
                        if j % 2 == 0 { minor } else { minor.scale(-1.0) }
                    })
                    .collect();
                let jk = &levels[k];
                let mut dots = Vec::with_capacity(jk.rows);
                for i in 0..jk.rows {
                    let mut dot = Poly::zero();
                    for (j, nj) in n.iter().enumerate() {
                        dot = dot.add(&jk.at(i, j).mul_checked(nj, &self.symbols, what)?);
                    }
                    dots.push(dot);
                }
                self.shown.entry(name.clone()).or_default().products = Some((dots, n));
            }
            let det = det.mul_checked(&level_dens[k], &self.symbols, what)?;
            let form = if cross_form {
                format!(
                    " = (J{} n) nᵀ / |n|², n the cross product of J_A's rows (J_A n = 0)",
                    k + 1
                )
            } else {
                String::new()
            };
            self.push(
                name.clone(),
                format!(
                    "level {} projected into the null space of levels 1..{k}: J{} (I − J_A⁺ J_A){form}",
                    k + 1,
                    k + 1
                ),
                "projected",
                Fraction {
                    numerator: num,
                    denominator: det,
                },
                Numeric::Projected(k),
            );
            let kept: Vec<Poly> = den_squares.into_iter().filter(|m| !m.is_zero()).collect();
            if !kept.is_empty() {
                self.shown.entry(name).or_default().denominator_squares = Some(kept);
            }
        }
        Ok(())
    }

    /// B, Γ, c and g; returns B when the constraints need it.
    pub(super) fn derive_dynamics(&mut self) -> Result<Option<Matrix>> {
        let (scenario, w) = (self.scenario, self.w);
        let model = &scenario.model;
        let nq = model.nq();
        let _ = (w, nq);
        // ---- dynamics
        let needs_b = w.dynamics || (w.constraints && !scenario.constraints.is_empty());
        let b = if needs_b {
            Some(self.chain.inertia_matrix(&self.symbols)?)
        } else {
            None
        };
        if w.dynamics
            && let Some(b) = &b
        {
            self.push(
                "B".into(),
                "inertia matrix B(q), from the kinetic energy T = ½ q̇ᵀ B q̇".into(),
                "dynamics",
                Fraction::polynomial(b.clone()),
                Numeric::InertiaMatrix,
            );
            let (c, gammas) = christoffel(b, &self.symbols)?;
            let mut names = Vec::new();
            let mut values = Vec::new();
            for ((i, j, k), g) in gammas {
                names.push(format!("Γ{}{}{}", i + 1, j + 1, k + 1));
                values.push(g);
            }
            if !values.is_empty() {
                let title =
                    "Christoffel symbols Γᵢⱼₖ = ½(∂Bᵢⱼ/∂qₖ + ∂Bᵢₖ/∂qⱼ − ∂Bⱼₖ/∂qᵢ), non-zero, j ≤ k"
                        .to_string();
                self.push(
                    "Γ".into(),
                    title,
                    "dynamics",
                    Fraction::polynomial(Matrix::column(values)),
                    Numeric::None,
                );
                self.gamma_labels = names;
            }
            self.push(
                "c".into(),
                "Coriolis and centrifugal terms c(q, q̇) = Σⱼₖ Γᵢⱼₖ q̇ⱼ q̇ₖ".into(),
                "dynamics",
                Fraction::polynomial(Matrix::column(c)),
                Numeric::Coriolis,
            );
            let g = self.chain.gravity_vector(&self.symbols)?;
            self.push(
                "g".into(),
                "gravity terms g(q) = ∂U/∂q".into(),
                "dynamics",
                Fraction::polynomial(Matrix::column(g)),
                Numeric::Gravity,
            );
        }

        Ok(b)
    }

    /// h, A, Ȧ, and with B, A B⁻¹ Aᵀ and A_B#.
    pub(super) fn derive_constraints(&mut self, b: Option<&Matrix>) -> Result<()> {
        let (scenario, w) = (self.scenario, self.w);
        let model = &scenario.model;
        let nq = model.nq();
        let _ = (w, nq);
        // ---- constraints
        if w.constraints && !scenario.constraints.is_empty() {
            let mut h_all: Vec<Poly> = Vec::new();
            for (ci, c) in scenario.constraints.iter().enumerate() {
                let file = scenario.file.constraints.get(ci);
                let rows = constraint_h(
                    c,
                    file,
                    &self.chain,
                    &mut self.symbols,
                    &model.coordinates().names,
                )?;
                if rows.len() == 1 {
                    self.h_labels.push(format!("h[{}]", c.name));
                } else {
                    self.h_labels
                        .extend((1..=rows.len()).map(|r| format!("h[{}.{r}]", c.name)));
                }
                h_all.extend(rows);
            }
            let a = self.chain.jacobian(&h_all, &self.symbols);
            let mut adot = Matrix::zeros(a.rows, a.cols);
            for (e, out) in a.entries.iter().zip(adot.entries.iter_mut()) {
                *out = self.symbols.time_derivative(e);
            }
            let names: Vec<&str> = scenario
                .constraints
                .iter()
                .map(|c| c.name.as_str())
                .collect();
            self.push(
                "h".into(),
                format!("constraints h(q) = 0 ({})", names.join(", ")),
                "constraints",
                Fraction::polynomial(Matrix::column(h_all)),
                Numeric::ConstraintH,
            );
            self.push(
                "A".into(),
                "constraint Jacobian A(q) = ∂h/∂q".into(),
                "constraints",
                Fraction::polynomial(a.clone()),
                Numeric::ConstraintA,
            );
            self.push(
                "Ȧ".into(),
                "its time derivative Ȧ(q, q̇) = Σₖ ∂A/∂qₖ q̇ₖ".into(),
                "constraints",
                Fraction::polynomial(adot),
                Numeric::ConstraintAdot,
            );
            if let Some(b) = b {
                if nq > 4 || a.rows > 4 {
                    self.notes.push(format!(
                        "A B⁻¹ Aᵀ and A_B#: the symbolic inverse is limited to 4×4 (B is {nq}×{nq}, A has {} rows)",
                        a.rows
                    ));
                } else {
                    let what = "A_B#";
                    let detb = b.det(&self.symbols, what)?;
                    let adjb = b.adjugate(&self.symbols, what)?;
                    let at = a.transpose();
                    let adjb_at = adjb.mul(&at, &self.symbols, what)?;
                    let n = a.mul(&adjb_at, &self.symbols, what)?;
                    self.push(
                        "A B⁻¹ Aᵀ".into(),
                        "the constraint-space inverse inertia, A adj(B) Aᵀ / det B".into(),
                        "constraints",
                        Fraction {
                            numerator: n.clone(),
                            denominator: detb,
                        },
                        Numeric::ABAt,
                    );
                    let detn = n.det(&self.symbols, what)?;
                    if detn.is_zero() {
                        self.notes.push(
                            "A_B#: A B⁻¹ Aᵀ is singular at every configuration (the constraints are redundant or A is zero)"
                                .into(),
                        );
                    } else {
                        let adjn = n.adjugate(&self.symbols, what)?;
                        let num = adjb_at.mul(&adjn, &self.symbols, what)?;
                        self.push(
                            "A_B#".into(),
                            "dynamically consistent pseudoinverse B⁻¹ Aᵀ (A B⁻¹ Aᵀ)⁻¹".into(),
                            "constraints",
                            Fraction {
                                numerator: num,
                                denominator: detn,
                            },
                            Numeric::DynamicPinv,
                        );
                    }
                }
            }
        }

        Ok(())
    }

    /// A group asked for by name that gives nothing says why.
    pub(super) fn explain_missing(&mut self) {
        let (scenario, w) = (self.scenario, self.w);
        let model = &scenario.model;
        let nq = model.nq();
        let _ = (w, nq);
        // ---- a group asked for by name that gives nothing says why
        if w != What::all() {
            let tasks = scenario.stack.as_ref().map_or(0, |s| s.tasks().len());
            let levels = scenario.stack.as_ref().map_or(0, |s| s.levels().len());
            let reasons = [
                (
                    w.jacobians,
                    "jacobians",
                    tasks == 0,
                    "the scenario has no tasks",
                ),
                (w.det, "det", tasks == 0, "the scenario has no tasks"),
                (
                    w.projected,
                    "projected",
                    levels < 2,
                    "the stack has fewer than two priority levels",
                ),
                (
                    w.constraints,
                    "constraints",
                    scenario.constraints.is_empty(),
                    "the scenario has no constraints",
                ),
            ];
            for (asked, group, empty, why) in reasons {
                if asked && empty && !self.quantities.iter().any(|q| q.group == group) {
                    self.notes
                        .push(format!("nothing to derive for '{group}': {why}"));
                }
            }
        }
    }

    /// Simplifies every quantity (its entries and denominator, in their shown forms).
    pub(super) fn simplify_all(&mut self) -> Result<()> {
        // ---- simplify and check
        if let Some(g) = self.quantities.iter_mut().find(|q| q.name == "Γ") {
            g.labels = std::mem::take(&mut self.gamma_labels);
        }
        if let Some(h) = self.quantities.iter_mut().find(|q| q.name == "h") {
            h.labels = std::mem::take(&mut self.h_labels);
        }
        for q in self.quantities.iter_mut() {
            self.symbols.check_time(&q.name)?;
            let form = self.shown.remove(&q.name).unwrap_or_default();
            let mut simplified = |ps: &[Poly]| -> Vec<Tree> {
                ps.iter().map(|p| simplify(p, &mut self.symbols)).collect()
            };
            q.entries = match (form.squares, form.products) {
                (Some(minors), _) => {
                    q.square_bases = simplified(&minors);
                    vec![sum_of_squares(&q.square_bases)]
                }
                (None, Some((rows, cols))) => {
                    let (a, b) = (simplified(&rows), simplified(&cols));
                    a.iter()
                        .flat_map(|ai| b.iter().map(move |bj| multiply(ai.clone(), bj.clone())))
                        .collect()
                }
                (None, None) => simplified(&q.value.numerator.entries),
            };
            q.denominator = match (form.denominator_squares, q.value.denominator.as_constant()) {
                (Some(minors), _) => Some(sum_of_squares(&simplified(&minors))),
                (None, Some(1.0)) => None,
                (None, _) => Some(simplify(&q.value.denominator, &mut self.symbols)),
            };
        }
        Ok(())
    }
}
