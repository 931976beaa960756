//! The retention (`--retain-days D`): a task of the server removes, every so often, the
//! finished jobs (succeeded, failed, cancelled) whose finish time is more than D days ago,
//! with their results and mode shapes; a study's points stay (docs/service.md, "Removing
//! jobs"). Every pass that removes something logs how many; `/metrics` counts them
//! (`boomcuf_jobs_removed_retention_total`).

use super::metrics::Metrics;
use super::store::Store;
use std::sync::atomic::Ordering;
use std::sync::Arc;
use std::time::Duration;

/// Jobs removed per store transaction (a pass repeats until fewer are found), so that a
/// first pass over a large store does not hold the store for long.
const BATCH: usize = 500;

/// Between passes: a tenth of the retention, at least a second and at most an hour.
pub fn interval(age: Duration) -> Duration {
    (age / 10).clamp(Duration::from_secs(1), Duration::from_secs(3600))
}

/// Starts the retention task on the current runtime.
pub fn spawn(store: Arc<Store>, metrics: Arc<Metrics>, days: f64) {
    let age = Duration::from_secs_f64(days * 86_400.0);
    let every = interval(age);
    tracing::info!(
        retain_days = days,
        every_s = every.as_secs_f64(),
        "retention: finished jobs are removed once older than this"
    );
    tokio::spawn(async move {
        loop {
            tokio::time::sleep(every).await;
            pass(&store, &metrics, age, days).await;
        }
    });
}

/// One pass: batches until a batch is not full; errors are logged and retried next pass.
async fn pass(store: &Arc<Store>, metrics: &Metrics, age: Duration, days: f64) {
    let mut removed = 0usize;
    loop {
        let s = store.clone();
        let batch = tokio::task::spawn_blocking(move || s.purge_finished(age, BATCH)).await;
        match batch {
            Ok(Ok(ids)) => {
                removed += ids.len();
                metrics
                    .removed_retention
                    .fetch_add(ids.len() as u64, Ordering::Relaxed);
                for id in &ids {
                    tracing::debug!(job = %id, "retention: removed");
                }
                if ids.len() < BATCH {
                    break;
                }
            }
            Ok(Err(e)) => {
                tracing::warn!(error = %e, "retention: could not remove old jobs; retrying at the next pass");
                break;
            }
            Err(e) => {
                tracing::warn!(error = %e, "retention: the pass did not finish");
                break;
            }
        }
    }
    if removed > 0 {
        tracing::info!(
            removed,
            retain_days = days,
            "retention: removed finished jobs older than --retain-days"
        );
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn passes_are_a_tenth_of_the_retention_within_a_second_and_an_hour() {
        let day = Duration::from_secs(86_400);
        assert_eq!(interval(day * 30), Duration::from_secs(3600));
        assert_eq!(interval(day / 24), Duration::from_secs(360));
        assert_eq!(
            interval(Duration::from_secs_f64(0.864)),
            Duration::from_secs(1)
        );
    }
}
