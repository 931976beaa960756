//! A study computed in this process (`boomcuf study FILE`): the points on `workers`
//! single-threaded runs at once (the service's rule: several single-threaded jobs, never
//! nested threads; docs/service.md, "Throughput"), identical points computed once, and the
//! table built from the results exactly as the service builds it.

use super::expand::StudyPoint;
use super::spec::StudyRequest;
use super::table::{row_outputs, StudyRow, StudyTable};
use crate::analysis::{run_with, AnalysisResult, Control, RunSettings};
use crate::solver::RestShare;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::{Arc, Mutex};

/// How far an in-process study has got.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct StudyProgress {
    /// Distinct analyses finished (identical points are one analysis).
    pub done: usize,
    /// Distinct analyses running now.
    pub running: usize,
    /// Distinct analyses in all.
    pub total: usize,
}

/// Runs every distinct point on `workers` threads, calling `on_progress` (from the worker
/// threads, serialized) whenever an analysis starts or ends; returns the table.
pub fn run_study(
    study: &StudyRequest,
    points: &[StudyPoint],
    workers: usize,
    on_progress: &(dyn Fn(StudyProgress) + Sync),
) -> StudyTable {
    let (distinct, of_point) = distinct_requests(points);
    let results: Vec<Mutex<Option<Result<AnalysisResult, String>>>> =
        distinct.iter().map(|_| Mutex::new(None)).collect();
    let next = AtomicUsize::new(0);
    let counts = Mutex::new(StudyProgress {
        done: 0,
        running: 0,
        total: distinct.len(),
    });
    let report = |f: &dyn Fn(&mut StudyProgress)| {
        let mut c = counts.lock().unwrap_or_else(|e| e.into_inner());
        f(&mut c);
        on_progress(*c);
    };
    // Points with the same boom and tip body (a study over the hub radius, the spin range or
    // the prestress model) make the factor of `K_e`, the modes at rest and the coarser
    // restrictions once (`solver::RestShare`); one entry per worker and one more, so that a
    // worker's entry outlives its neighbour's next boom.
    let settings = Arc::new(RunSettings {
        threads: 1,
        rest: Some(Arc::new(RestShare::new(workers.max(1) + 1))),
        ..RunSettings::default()
    });
    std::thread::scope(|s| {
        for _ in 0..workers.clamp(1, distinct.len().max(1)) {
            s.spawn(|| loop {
                let d = next.fetch_add(1, Ordering::SeqCst);
                let Some(&i) = distinct.get(d) else { break };
                report(&|c| c.running += 1);
                let outcome = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
                    run_with(&points[i].request, &settings, &mut |_| Control::Continue)
                }));
                let r = match outcome {
                    Ok(Ok(result)) => Ok(result),
                    Ok(Err(e)) => Err(format!("solver: {e}")),
                    Err(_) => Err("internal: the solver stopped unexpectedly".to_string()),
                };
                *results[d].lock().unwrap_or_else(|e| e.into_inner()) = Some(r);
                report(&|c| {
                    c.running -= 1;
                    c.done += 1;
                });
            });
        }
    });
    let rows = points
        .iter()
        .zip(&of_point)
        .map(|(p, &d)| study_row(study, p, d, &results[d]))
        .collect();
    StudyTable {
        parameters: study.parameters.iter().map(|p| p.name.clone()).collect(),
        outputs: study.outputs.clone(),
        rows,
    }
}

/// The points whose requests are distinct (the first of each), and for each point the index
/// of its request among them: identical requests (the same JSON, every default filled in)
/// are computed once.
fn distinct_requests(points: &[StudyPoint]) -> (Vec<usize>, Vec<usize>) {
    let keys: Vec<String> = points
        .iter()
        .map(|p| serde_json::to_string(&p.request).unwrap_or_default())
        .collect();
    let mut distinct: Vec<usize> = Vec::new();
    let mut of_point = Vec::with_capacity(points.len());
    for (i, k) in keys.iter().enumerate() {
        match distinct.iter().position(|&j| keys[j] == *k) {
            Some(d) => of_point.push(d),
            None => {
                of_point.push(distinct.len());
                distinct.push(i);
            }
        }
    }
    (distinct, of_point)
}

/// The table row of point `p`, computed as distinct request `d` (`result`: its outcome).
fn study_row(
    study: &StudyRequest,
    p: &StudyPoint,
    d: usize,
    result: &Mutex<Option<Result<AnalysisResult, String>>>,
) -> StudyRow {
    let slot = result.lock().unwrap_or_else(|e| e.into_inner());
    let (status, outputs, error) = match slot.as_ref() {
        Some(Ok(res)) => (
            "succeeded",
            Some(row_outputs(
                &study.outputs,
                &p.request.output.engine_orders,
                res,
            )),
            None,
        ),
        Some(Err(e)) => ("failed", None, Some(e.clone())),
        None => ("failed", None, Some("internal: not computed".to_string())),
    };
    StudyRow {
        index: p.index,
        parameters: study
            .parameters
            .iter()
            .zip(&p.values)
            .map(|(q, v)| (q.name.clone(), v.clone()))
            .collect(),
        job_id: format!("local-{d}"),
        status: status.to_string(),
        outputs,
        error,
    }
}
