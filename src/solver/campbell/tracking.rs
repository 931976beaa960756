//! Branch tracking (docs/theory.md section 7): modes of neighbouring spin points are matched
//! by the mass-weighted MAC, solved as an assignment (Hungarian algorithm), so branches follow
//! the physics through veering and crossings instead of the frequency order.

use super::sweep::SweepPoint;
use crate::solver::qep::reduced::{mac_of, ReducedBasis};

/// Branch of every mode of every point: `branch[p][k]` for mode `k` of point `p`, and the
/// smallest MAC seen along each branch.
pub fn track_branches(rb: &ReducedBasis, points: &[SweepPoint]) -> (Vec<Vec<usize>>, Vec<f64>) {
    let Some(first) = points.first() else {
        return (Vec::new(), Vec::new());
    };
    let n = first.modes.len();
    let mut assign: Vec<Vec<usize>> = vec![(0..n).collect()];
    let mut min_mac = vec![1.0f64; n];
    let mass_products = |p: &SweepPoint| -> Vec<Vec<_>> {
        p.modes.iter().map(|m| rb.mass_times(&m.vector)).collect()
    };
    let mut prev_m = mass_products(first);
    for p in 1..points.len() {
        let (prev, cur) = (&points[p - 1], &points[p]);
        let cur_m = mass_products(cur);
        let size = prev.modes.len().max(cur.modes.len());
        // cost[i][j]: branch of previous mode i continued by current mode j.
        let mut cost = vec![vec![1.0; size]; size];
        let mut macs = vec![vec![0.0; size]; size];
        for (i, a) in prev.modes.iter().enumerate() {
            for (j, b) in cur.modes.iter().enumerate() {
                let mac = mac_of(&a.vector, &prev_m[i], &b.vector, &cur_m[j]);
                macs[i][j] = mac;
                cost[i][j] = 1.0 - mac;
            }
        }
        let matching = hungarian(&cost);
        let mut branch_of = vec![usize::MAX; cur.modes.len()];
        for (i, &j) in matching.iter().enumerate() {
            if i < prev.modes.len() && j < cur.modes.len() {
                let b = assign[p - 1][i];
                branch_of[j] = b;
                if b < min_mac.len() {
                    min_mac[b] = min_mac[b].min(macs[i][j]);
                }
            }
        }
        // Modes that continue no previous one (the kept count changed) open new branches.
        for b in branch_of.iter_mut() {
            if *b == usize::MAX {
                *b = min_mac.len();
                min_mac.push(1.0);
            }
        }
        assign.push(branch_of);
        prev_m = cur_m;
    }
    (assign, min_mac)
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
    use super::hungarian;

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
