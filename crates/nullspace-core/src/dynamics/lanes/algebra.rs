//! Spatial algebra on lanes: every scalar of [`crate::spatial`] becomes a [`V`] holding the
//! same quantity for [`LANES`](super::LANES) states at once (structure of arrays).
//!
//! Everything here is in a body's own (lane) frame, rows `[linear; angular]`, as in
//! Featherstone 2008, §2 (body coordinates):
//!
//! ```text
//! motion  m = (v, ω),  force f = (n, τ)
//! m × m'  = (ω × v' + v × ω', ω × ω'),     m ×* f = (ω × n, ω × τ + v × n)
//! X = (E, p): child axes in the parent E (columns), child origin p (parent axes)
//!   motion parent → child:  ω_c = Eᵀ ω,  v_c = Eᵀ (v + ω × p)
//!   force  child → parent:  n_p = E n,   τ_p = E τ + p × n_p
//! inertia I = [M H; Hᵀ J] (M, J symmetric), f = I m: n = M v + H ω, τ = Hᵀ v + J ω
//!   child → parent:  M' = E M Eᵀ, H' = E H Eᵀ, J' = E J Eᵀ, then with P = [p]×
//!   M_p = M',  H_p = H' − M' P,  J_p = J' + P H' − H'ᵀ P − P M' P
//! ```

use super::V;

/// A 3-vector of lanes.
#[derive(Debug, Clone, Copy, Default)]
pub(super) struct V3 {
    pub x: V,
    pub y: V,
    pub z: V,
}

impl V3 {
    #[inline(always)]
    pub fn splat(a: &[f64; 3]) -> V3 {
        V3 {
            x: V::splat(a[0]),
            y: V::splat(a[1]),
            z: V::splat(a[2]),
        }
    }
    #[inline(always)]
    pub fn add(self, o: V3) -> V3 {
        V3 {
            x: self.x + o.x,
            y: self.y + o.y,
            z: self.z + o.z,
        }
    }
    #[inline(always)]
    pub fn sub(self, o: V3) -> V3 {
        V3 {
            x: self.x - o.x,
            y: self.y - o.y,
            z: self.z - o.z,
        }
    }
    #[inline(always)]
    pub fn scale(self, s: V) -> V3 {
        V3 {
            x: self.x * s,
            y: self.y * s,
            z: self.z * s,
        }
    }
    /// `self + o s`.
    #[inline(always)]
    pub fn add_scaled(self, o: V3, s: V) -> V3 {
        V3 {
            x: o.x.mul_add(s, self.x),
            y: o.y.mul_add(s, self.y),
            z: o.z.mul_add(s, self.z),
        }
    }
    #[inline(always)]
    pub fn dot(self, o: V3) -> V {
        self.z.mul_add(o.z, self.y.mul_add(o.y, self.x * o.x))
    }
    #[inline(always)]
    pub fn cross(self, o: V3) -> V3 {
        V3 {
            x: self.y.mul_sub(o.z, self.z * o.y),
            y: self.z.mul_sub(o.x, self.x * o.z),
            z: self.x.mul_sub(o.y, self.y * o.x),
        }
    }
}

/// A 3×3 matrix of lanes by columns.
#[derive(Debug, Clone, Copy, Default)]
pub(super) struct M3 {
    pub c: [V3; 3],
}

impl M3 {
    /// `M x`.
    #[inline(always)]
    pub fn mul(&self, x: V3) -> V3 {
        let [c0, c1, c2] = self.c;
        c0.scale(x.x).add_scaled(c1, x.y).add_scaled(c2, x.z)
    }
    /// `Mᵀ x`.
    #[inline(always)]
    pub fn tmul(&self, x: V3) -> V3 {
        let [c0, c1, c2] = self.c;
        V3 {
            x: c0.dot(x),
            y: c1.dot(x),
            z: c2.dot(x),
        }
    }
}

/// A symmetric 3×3 matrix of lanes: `xx, xy, xz, yy, yz, zz`.
#[derive(Debug, Clone, Copy, Default)]
pub(super) struct S3 {
    pub xx: V,
    pub xy: V,
    pub xz: V,
    pub yy: V,
    pub yz: V,
    pub zz: V,
}

impl S3 {
    #[inline(always)]
    pub fn splat(a: &[f64; 6]) -> S3 {
        S3 {
            xx: V::splat(a[0]),
            xy: V::splat(a[1]),
            xz: V::splat(a[2]),
            yy: V::splat(a[3]),
            yz: V::splat(a[4]),
            zz: V::splat(a[5]),
        }
    }
    #[inline(always)]
    pub fn mul(&self, x: V3) -> V3 {
        V3 {
            x: self.xz.mul_add(x.z, self.xy.mul_add(x.y, self.xx * x.x)),
            y: self.yz.mul_add(x.z, self.yy.mul_add(x.y, self.xy * x.x)),
            z: self.zz.mul_add(x.z, self.yz.mul_add(x.y, self.xz * x.x)),
        }
    }
    #[inline(always)]
    pub fn add(&self, o: &S3) -> S3 {
        S3 {
            xx: self.xx + o.xx,
            xy: self.xy + o.xy,
            xz: self.xz + o.xz,
            yy: self.yy + o.yy,
            yz: self.yz + o.yz,
            zz: self.zz + o.zz,
        }
    }
    /// `self − a bᵀ s` symmetrised for `a = b` (callers pass the same vector twice).
    #[inline(always)]
    pub fn sub_outer(&self, a: V3, s: V) -> S3 {
        let (x, y, z) = (a.x * s, a.y * s, a.z * s);
        S3 {
            xx: self.xx - x * a.x,
            xy: self.xy - x * a.y,
            xz: self.xz - x * a.z,
            yy: self.yy - y * a.y,
            yz: self.yz - y * a.z,
            zz: self.zz - z * a.z,
        }
    }
    /// The columns as a general matrix.
    #[inline(always)]
    pub fn full(&self) -> M3 {
        M3 {
            c: [
                V3 {
                    x: self.xx,
                    y: self.xy,
                    z: self.xz,
                },
                V3 {
                    x: self.xy,
                    y: self.yy,
                    z: self.yz,
                },
                V3 {
                    x: self.xz,
                    y: self.yz,
                    z: self.zz,
                },
            ],
        }
    }
    /// `E S Eᵀ` (symmetric).
    #[inline(always)]
    pub fn rotated(&self, e: &M3) -> S3 {
        // T = E S (columns E s_k), then (T Eᵀ)_ij = Σ_k T_ik E_jk = row i of T · row j of E
        let s = self.full();
        let t = M3 {
            c: [e.mul(s.c[0]), e.mul(s.c[1]), e.mul(s.c[2])],
        };
        let tr = rows(&t);
        let er = rows(e);
        S3 {
            xx: tr[0].dot(er[0]),
            xy: tr[0].dot(er[1]),
            xz: tr[0].dot(er[2]),
            yy: tr[1].dot(er[1]),
            yz: tr[1].dot(er[2]),
            zz: tr[2].dot(er[2]),
        }
    }
}

/// The rows of `m`.
#[inline(always)]
pub(super) fn rows(m: &M3) -> [V3; 3] {
    let [a, b, c] = m.c;
    [
        V3 {
            x: a.x,
            y: b.x,
            z: c.x,
        },
        V3 {
            x: a.y,
            y: b.y,
            z: c.y,
        },
        V3 {
            x: a.z,
            y: b.z,
            z: c.z,
        },
    ]
}

/// `E H Eᵀ` for a general `H`.
#[inline(always)]
pub(super) fn rotated_general(h: &M3, e: &M3) -> M3 {
    let t = M3 {
        c: [e.mul(h.c[0]), e.mul(h.c[1]), e.mul(h.c[2])],
    };
    // (T Eᵀ) column j = T (row j of E)
    let er = rows(e);
    M3 {
        c: [t.mul(er[0]), t.mul(er[1]), t.mul(er[2])],
    }
}

/// A spatial motion or force of lanes, `[lin; ang]`.
#[derive(Debug, Clone, Copy, Default)]
pub(super) struct Sv {
    pub l: V3,
    pub w: V3,
}

impl Sv {
    #[inline(always)]
    pub fn add(self, o: Sv) -> Sv {
        Sv {
            l: self.l.add(o.l),
            w: self.w.add(o.w),
        }
    }
    #[inline(always)]
    pub fn add_scaled(self, o: Sv, s: V) -> Sv {
        Sv {
            l: self.l.add_scaled(o.l, s),
            w: self.w.add_scaled(o.w, s),
        }
    }
    /// The pairing `self · o` (power of a motion and a force).
    #[inline(always)]
    pub fn dot(self, o: Sv) -> V {
        self.l.dot(o.l) + self.w.dot(o.w)
    }
    /// `self ×* f` (self a motion, `f` a force).
    #[inline(always)]
    pub fn cross_force(self, f: Sv) -> Sv {
        Sv {
            l: self.w.cross(f.l),
            w: self.w.cross(f.w).add(self.l.cross(f.l)),
        }
    }
}

/// A placement `X = (E, p)` of a child lane frame in its parent's.
#[derive(Debug, Clone, Copy, Default)]
pub(super) struct Xf {
    pub e: M3,
    pub p: V3,
}

impl Xf {
    /// A parent motion in the child frame.
    #[inline(always)]
    pub fn motion_in(&self, m: Sv) -> Sv {
        Sv {
            l: self.e.tmul(m.l.add(m.w.cross(self.p))),
            w: self.e.tmul(m.w),
        }
    }
    /// A child force in the parent frame.
    #[inline(always)]
    pub fn force_out(&self, f: Sv) -> Sv {
        let n = self.e.mul(f.l);
        Sv {
            l: n,
            w: self.e.mul(f.w).add(self.p.cross(n)),
        }
    }
}

/// A spatial (rigid or articulated) inertia of lanes, `[M H; Hᵀ J]`.
#[derive(Debug, Clone, Copy, Default)]
pub(super) struct Si {
    pub m: S3,
    pub h: M3,
    pub j: S3,
}

impl Si {
    /// `I m` as a force.
    #[inline(always)]
    pub fn apply(&self, x: Sv) -> Sv {
        Sv {
            l: self.m.mul(x.l).add(self.h.mul(x.w)),
            w: self.h.tmul(x.l).add(self.j.mul(x.w)),
        }
    }
    #[inline(always)]
    pub fn add(&self, o: &Si) -> Si {
        Si {
            m: self.m.add(&o.m),
            h: M3 {
                c: [
                    self.h.c[0].add(o.h.c[0]),
                    self.h.c[1].add(o.h.c[1]),
                    self.h.c[2].add(o.h.c[2]),
                ],
            },
            j: self.j.add(&o.j),
        }
    }
    /// `I − u uᵀ s` for `u = (ul, uw)`.
    #[inline(always)]
    pub fn sub_outer(&self, u: Sv, s: V) -> Si {
        let ls = u.l.scale(s);
        Si {
            m: self.m.sub_outer(u.l, s),
            // H −= ul uwᵀ s: column k −= (ul s) uw_k
            h: M3 {
                c: [
                    self.h.c[0].add_scaled(ls, -u.w.x),
                    self.h.c[1].add_scaled(ls, -u.w.y),
                    self.h.c[2].add_scaled(ls, -u.w.z),
                ],
            },
            j: self.j.sub_outer(u.w, s),
        }
    }
    /// The inertia in the parent frame: `Xᵀ I X` (module docs).
    #[inline(always)]
    pub fn in_parent(&self, x: &Xf) -> Si {
        let m = self.m.rotated(&x.e);
        let h = rotated_general(&self.h, &x.e);
        let j = self.j.rotated(&x.e);
        let p = x.p;
        // A = M P: column k of P is p × e_k... P e_x = (0, p.z, −p.y), P e_y = (−p.z, 0, p.x),
        // P e_z = (p.y, −p.x, 0)
        let mf = m.full();
        let a = M3 {
            c: [
                mf.c[1].scale(p.z).sub(mf.c[2].scale(p.y)),
                mf.c[2].scale(p.x).sub(mf.c[0].scale(p.z)),
                mf.c[0].scale(p.y).sub(mf.c[1].scale(p.x)),
            ],
        };
        let hp = M3 {
            c: [h.c[0].sub(a.c[0]), h.c[1].sub(a.c[1]), h.c[2].sub(a.c[2])],
        };
        // B = P H (column k = p × h_k); J_p = J + B + Bᵀ − P A, with P A column k = p × a_k
        let b = [p.cross(h.c[0]), p.cross(h.c[1]), p.cross(h.c[2])];
        let pa = [p.cross(a.c[0]), p.cross(a.c[1]), p.cross(a.c[2])];
        let jp = S3 {
            xx: j.xx + (b[0].x + b[0].x) - pa[0].x,
            xy: j.xy + (b[1].x + b[0].y) - pa[1].x,
            xz: j.xz + (b[2].x + b[0].z) - pa[2].x,
            yy: j.yy + (b[1].y + b[1].y) - pa[1].y,
            yz: j.yz + (b[2].y + b[1].z) - pa[2].y,
            zz: j.zz + (b[2].z + b[2].z) - pa[2].z,
        };
        Si { m, h: hp, j: jp }
    }
}
