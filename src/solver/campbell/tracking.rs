//! Branch tracking (docs/theory.md section 7.2): modes of neighbouring spin points are matched
//! by the mass-weighted MAC, solved as an assignment (Hungarian algorithm), so branches follow
//! the physics through veering and crossings instead of the frequency order. The candidates
//! are the reported modes and the spare ones just above them, and no join is made below
//! [`MAC_FLOOR`]: a branch leaving the window continues among the spare modes (and is no
//! longer reported) instead of being joined to an unrelated mode entering it, and a mode that
//! matches nothing well enough starts a new branch.

use super::sweep::SweepPoint;
use crate::solver::qep::reduced::{mac_of, ReducedBasis};

/// No branch is continued through a join whose MAC is below this. Measured
/// (`cargo run --release --example tracking_study`, docs/validation.md "Branch tracking"): the
/// joins the tracking makes on the paper's twelve configurations (201 points, 0.1 rad/s
/// steps) have MAC >= 0.962 (the heaviest tip body at the largest base radius), while the
/// joins a perfect assignment on the reported modes forced where a branch left the window
/// (six of the twelve, and the 3-mode test sweep) had MAC below 1e-4: unrelated shapes are
/// nearly M-orthogonal. 0.5 sits between the two with a wide margin on both sides.
pub const MAC_FLOOR: f64 = 0.5;

/// Cost of leaving one side of a possible join unmatched in the assignment: half of
/// `1 - MAC_FLOOR`, so that a pair is matched when its MAC is above the floor (at the floor
/// itself, joining and leaving both alone cost the same).
const UNMATCHED_COST: f64 = 0.5 * (1.0 - MAC_FLOOR);
/// Cost of a join below the floor (never chosen: every assignment has a cheaper completion).
const FORBIDDEN_COST: f64 = 1e6;

/// How a reported branch starts or ends.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum BranchEnd {
    /// At the first (or last) spin point of the sweep.
    Sweep,
    /// It enters (leaves) the reported window: its mode is a spare one next door.
    Window,
    /// No mode of the neighbouring point matches it with a MAC of at least [`MAC_FLOOR`].
    MacFloor,
}

/// The branches through a sweep.
#[derive(Clone, Debug, Default)]
pub struct Tracking {
    /// `branch[p][k]`: branch of reported mode `k` of point `p` (branches are numbered in the
    /// order they first appear among the reported modes: by frequency at the first point).
    pub branch: Vec<Vec<usize>>,
    /// `spare_branch[p][s]`: the branch of spare mode `s` of point `p`, if that branch is
    /// reported somewhere.
    pub spare_branch: Vec<Vec<Option<usize>>>,
    /// `join_mac[p][k]`: MAC of reported mode `k` of point `p` with its branch's mode at
    /// point `p - 1` (reported or spare); `None` where the branch starts.
    pub join_mac: Vec<Vec<Option<f64>>>,
    /// Per branch: the smallest MAC of its joins between its first and last reported point.
    pub min_mac: Vec<f64>,
    /// Per branch: first and last point where it is reported, and how it starts and ends.
    pub first_point: Vec<usize>,
    pub last_point: Vec<usize>,
    pub starts: Vec<BranchEnd>,
    pub ends: Vec<BranchEnd>,
}

impl Tracking {
    /// Number of reported branches.
    pub fn count(&self) -> usize {
        self.min_mac.len()
    }
}

/// A point's candidate vectors (reported, then spare modes) and their `M` products.
type Candidates<'a> = (Vec<&'a [faer::c64]>, Vec<Vec<faer::c64>>);

/// The branches through `points`, tracked on each point's reported and spare modes.
pub fn track(rb: &ReducedBasis, points: &[SweepPoint]) -> Tracking {
    fn candidates(p: &SweepPoint) -> Vec<&[faer::c64]> {
        p.modes
            .iter()
            .chain(p.spare.iter())
            .map(|m| m.vector.as_slice())
            .collect()
    }
    // Internal tracks over all candidates: `track[p][k]`, and per point the MAC of each
    // candidate's join with point p - 1 (`None`: its track starts there).
    let mut tracks: Vec<Vec<usize>> = Vec::with_capacity(points.len());
    let mut macs: Vec<Vec<Option<f64>>> = Vec::with_capacity(points.len());
    let mut next_track = 0usize;
    let mut prev: Option<Candidates<'_>> = None;
    for point in points {
        let cur = candidates(point);
        let cur_m: Vec<Vec<faer::c64>> = cur.iter().map(|v| rb.mass_times(v)).collect();
        let mut ids = vec![usize::MAX; cur.len()];
        let mut join = vec![None; cur.len()];
        if let Some((pv, pm)) = &prev {
            let mac = |i: usize, j: usize| mac_of(pv[i], &pm[i], cur[j], &cur_m[j]);
            let table: Vec<Vec<f64>> = (0..pv.len())
                .map(|i| (0..cur.len()).map(|j| mac(i, j)).collect())
                .collect();
            let p_last = tracks.last().map_or(&[][..], |t| t.as_slice());
            for (i, j) in match_above_floor(&table) {
                ids[j] = p_last[i];
                join[j] = Some(table[i][j]);
            }
        }
        for id in ids.iter_mut().filter(|id| **id == usize::MAX) {
            *id = next_track;
            next_track += 1;
        }
        tracks.push(ids);
        macs.push(join);
        prev = Some((cur, cur_m));
    }
    compact(points, &tracks, &macs, next_track)
}

/// The reported branches from the internal tracks: numbered by first reported appearance,
/// with their extent, ends and smallest join MAC.
fn compact(
    points: &[SweepPoint],
    tracks: &[Vec<usize>],
    macs: &[Vec<Option<f64>>],
    n_tracks: usize,
) -> Tracking {
    let mut id_of = vec![usize::MAX; n_tracks];
    let mut out = Tracking::default();
    for (p, point) in points.iter().enumerate() {
        for &t in &tracks[p][..point.modes.len()] {
            if id_of[t] == usize::MAX {
                id_of[t] = out.min_mac.len();
                out.min_mac.push(1.0);
                out.first_point.push(p);
                out.last_point.push(p);
            }
            out.last_point[id_of[t]] = p;
        }
    }
    for (p, point) in points.iter().enumerate() {
        let reported = point.modes.len();
        out.branch
            .push(tracks[p][..reported].iter().map(|&t| id_of[t]).collect());
        out.spare_branch.push(
            tracks[p][reported..]
                .iter()
                .map(|&t| (id_of[t] != usize::MAX).then_some(id_of[t]))
                .collect(),
        );
        out.join_mac.push(macs[p][..reported].to_vec());
        for (k, &t) in tracks[p].iter().enumerate() {
            let b = id_of[t];
            if b == usize::MAX || p <= out.first_point[b] || p > out.last_point[b] {
                continue;
            }
            if let Some(m) = macs[p][k] {
                out.min_mac[b] = out.min_mac[b].min(m);
            }
        }
    }
    let present = |p: usize, b: usize| -> bool {
        tracks
            .get(p)
            .is_some_and(|ts| ts.iter().any(|&t| id_of[t] == b))
    };
    for b in 0..out.min_mac.len() {
        let (first, last) = (out.first_point[b], out.last_point[b]);
        out.starts.push(if first == 0 {
            BranchEnd::Sweep
        } else if present(first - 1, b) {
            BranchEnd::Window
        } else {
            BranchEnd::MacFloor
        });
        out.ends.push(if last + 1 == points.len() {
            BranchEnd::Sweep
        } else if present(last + 1, b) {
            BranchEnd::Window
        } else {
            BranchEnd::MacFloor
        });
    }
    out
}

/// The joins `(i, j)` of the best assignment between the rows (previous point) and columns
/// (this point) of a MAC table in which no join is below [`MAC_FLOOR`] and any row or column
/// may stay unmatched: the square problem `[[C, U], [U, 0]]` (`C = 1 - MAC`, forbidden below
/// the floor; `U` the cost of leaving a row or a column alone).
fn match_above_floor(table: &[Vec<f64>]) -> Vec<(usize, usize)> {
    let rows = table.len();
    let cols = table.first().map_or(0, |r| r.len());
    let size = rows + cols;
    let cost: Vec<Vec<f64>> = (0..size)
        .map(|i| {
            (0..size)
                .map(|j| match (i < rows, j < cols) {
                    (true, true) if table[i][j] >= MAC_FLOOR => 1.0 - table[i][j],
                    (true, true) => FORBIDDEN_COST,
                    (false, false) => 0.0,
                    _ => UNMATCHED_COST,
                })
                .collect()
        })
        .collect();
    hungarian(&cost)
        .into_iter()
        .enumerate()
        .filter(|&(i, j)| i < rows && j < cols && table[i][j] >= MAC_FLOOR)
        .collect()
}

/// Minimum-cost perfect matching of a square cost matrix (Hungarian algorithm, O(n^3)):
/// `result[row] = column`.
pub fn hungarian(cost: &[Vec<f64>]) -> Vec<usize> {
    let n = cost.len();
    let inf = f64::INFINITY;
    // 1-based potentials (e-maxx formulation).
    let mut u = vec![0.0; n + 1];
    let mut v = vec![0.0; n + 1];
    let mut p = vec![0usize; n + 1];
    let mut way = vec![0usize; n + 1];
    for i in 1..=n {
        p[0] = i;
        let mut j0 = 0;
        let mut minv = vec![inf; n + 1];
        let mut used = vec![false; n + 1];
        loop {
            used[j0] = true;
            let i0 = p[j0];
            let mut delta = inf;
            let mut j1 = 0;
            for j in 1..=n {
                if !used[j] {
                    let cur = cost[i0 - 1][j - 1] - u[i0] - v[j];
                    if cur < minv[j] {
                        minv[j] = cur;
                        way[j] = j0;
                    }
                    if minv[j] < delta {
                        delta = minv[j];
                        j1 = j;
                    }
                }
            }
            for j in 0..=n {
                if used[j] {
                    u[p[j]] += delta;
                    v[j] -= delta;
                } else {
                    minv[j] -= delta;
                }
            }
            j0 = j1;
            if p[j0] == 0 {
                break;
            }
        }
        loop {
            let j1 = way[j0];
            p[j0] = p[j1];
            j0 = j1;
            if j0 == 0 {
                break;
            }
        }
    }
    let mut result = vec![0; n];
    for j in 1..=n {
        if p[j] > 0 {
            result[p[j] - 1] = j - 1;
        }
    }
    result
}

#[cfg(test)]
mod tests {
    use super::{hungarian, match_above_floor, MAC_FLOOR};

    #[test]
    fn no_join_below_the_floor_and_unmatched_sides_are_allowed() {
        // Row 0 continues as column 1; row 1 matches nothing above the floor (it left), and
        // column 0 (an entering mode) starts a new branch: a perfect assignment would have
        // joined row 1 to column 0 at MAC 0.05.
        let table = vec![vec![0.01, 0.98], vec![0.05, 0.02]];
        assert_eq!(match_above_floor(&table), vec![(0, 1)]);
        // Just above the floor a join is made, just below it none.
        let table = vec![vec![MAC_FLOOR + 1e-9]];
        assert_eq!(match_above_floor(&table), vec![(0, 0)]);
        let table = vec![vec![MAC_FLOOR - 1e-9]];
        assert_eq!(match_above_floor(&table), vec![]);
        // Rectangular: more candidates now than before.
        let table = vec![vec![0.1, 0.9, 0.0]];
        assert_eq!(match_above_floor(&table), vec![(0, 1)]);
    }

    #[test]
    fn hungarian_finds_the_optimal_assignment_not_the_greedy_one() {
        // Greedy row-by-row would take (0,0) = 0.1 and then (1,1) = 0.9: total 1.0.
        // The optimum is (0,1) + (1,0) = 0.2 + 0.2.
        let cost = vec![vec![0.1, 0.2], vec![0.2, 0.9]];
        assert_eq!(hungarian(&cost), vec![1, 0]);
        let cost = vec![
            vec![4.0, 1.0, 3.0],
            vec![2.0, 0.0, 5.0],
            vec![3.0, 2.0, 2.0],
        ];
        let a = hungarian(&cost);
        let total: f64 = a.iter().enumerate().map(|(i, &j)| cost[i][j]).sum();
        assert_eq!(total, 5.0);
    }
}
