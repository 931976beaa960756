//! Structured grids of quadratic serendipity nodes and their S8R / C3D20R connectivity.

/// S8R: corners counter-clockwise, then mid-sides, as (across, along) half-element offsets.
const S8R_OFFSETS: [(usize, usize); 8] = [
    (0, 0),
    (2, 0),
    (2, 2),
    (0, 2),
    (1, 0),
    (2, 1),
    (1, 2),
    (0, 1),
];

/// C3D20R: (xi, eta, zeta) half-element offsets of the 20 nodes in ccx order.
const C3D20_OFFSETS: [(usize, usize, usize); 20] = [
    (0, 0, 0),
    (2, 0, 0),
    (2, 2, 0),
    (0, 2, 0),
    (0, 0, 2),
    (2, 0, 2),
    (2, 2, 2),
    (0, 2, 2),
    (1, 0, 0),
    (2, 1, 0),
    (1, 2, 0),
    (0, 1, 0),
    (1, 0, 2),
    (2, 1, 2),
    (1, 2, 2),
    (0, 1, 2),
    (0, 0, 1),
    (2, 0, 1),
    (2, 2, 1),
    (0, 2, 1),
];

/// A structured grid of quadratic serendipity nodes over (across u, through t, along w), in
/// half-element index units; `nt = 0` is a surface (shell) grid.
pub(super) struct Grid {
    nu: usize,
    nt: usize,
    nw: usize,
    periodic_u: bool,
    /// Node ids (1-based; 0: not a node of the serendipity mesh).
    ids: Vec<usize>,
}

impl Grid {
    fn su(&self) -> usize {
        if self.periodic_u {
            2 * self.nu
        } else {
            2 * self.nu + 1
        }
    }
    fn st(&self) -> usize {
        2 * self.nt + 1
    }
    fn sw(&self) -> usize {
        2 * self.nw + 1
    }
    fn index(&self, iu: usize, it: usize, iw: usize) -> usize {
        let iu = iu % self.su();
        (iw * self.st() + it) * self.su() + iu
    }
    fn id(&self, iu: usize, it: usize, iw: usize) -> usize {
        self.ids[self.index(iu, it, iw)]
    }

    /// Numbers the nodes from `first_id`, along-major; returns the grid and the grid indices of
    /// each node in id order.
    pub(super) fn new(
        nu: usize,
        nt: usize,
        nw: usize,
        periodic_u: bool,
        first_id: usize,
    ) -> (Grid, Vec<(usize, usize, usize)>) {
        let mut g = Grid {
            nu,
            nt,
            nw,
            periodic_u,
            ids: Vec::new(),
        };
        g.ids = vec![0; g.su() * g.st() * g.sw()];
        let mut order = Vec::new();
        for iw in 0..g.sw() {
            for it in 0..g.st() {
                for iu in 0..g.su() {
                    let odd = (iu % 2) + (it % 2) + (iw % 2);
                    if odd <= 1 {
                        let k = g.index(iu, it, iw);
                        g.ids[k] = first_id + order.len();
                        order.push((iu, it, iw));
                    }
                }
            }
        }
        (g, order)
    }

    /// S8R shells of a surface grid.
    pub(super) fn shells(&self) -> Vec<Vec<usize>> {
        let mut out = Vec::with_capacity(self.nu * self.nw);
        for ew in 0..self.nw {
            for eu in 0..self.nu {
                out.push(
                    S8R_OFFSETS
                        .iter()
                        .map(|&(du, dw)| self.id(2 * eu + du, 0, 2 * ew + dw))
                        .collect(),
                );
            }
        }
        out
    }

    /// C3D20R bricks; `pos` gives node coordinates by id, used to orient each brick so that
    /// its Jacobian is positive.
    pub(super) fn bricks(&self, pos: &dyn Fn(usize) -> [f64; 3]) -> Vec<Vec<usize>> {
        let mut out = Vec::with_capacity(self.nu * self.nt * self.nw);
        for ew in 0..self.nw {
            for et in 0..self.nt {
                for eu in 0..self.nu {
                    let (u0, t0, w0) = (2 * eu, 2 * et, 2 * ew);
                    let make = |swap: bool| -> Vec<usize> {
                        C3D20_OFFSETS
                            .iter()
                            .map(|&(a, b, c)| {
                                let (du, dt) = if swap { (b, a) } else { (a, b) };
                                self.id(u0 + du, t0 + dt, w0 + c)
                            })
                            .collect()
                    };
                    let el = make(false);
                    if orientation(&el, pos) > 0.0 {
                        out.push(el);
                    } else {
                        out.push(make(true));
                    }
                }
            }
        }
        out
    }
}

/// Sign of the brick's Jacobian at its first corner (triple product of its edges there).
pub(super) fn orientation(el: &[usize], pos: &dyn Fn(usize) -> [f64; 3]) -> f64 {
    let p1 = pos(el[0]);
    let d = |k: usize| {
        let q = pos(el[k]);
        [q[0] - p1[0], q[1] - p1[1], q[2] - p1[2]]
    };
    let (a, b, c) = (d(1), d(3), d(4));
    a[0] * (b[1] * c[2] - b[2] * c[1]) - a[1] * (b[0] * c[2] - b[2] * c[0])
        + a[2] * (b[0] * c[1] - b[1] * c[0])
}
