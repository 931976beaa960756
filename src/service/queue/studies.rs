//! A study's points queued together: each as a single submission would be (an identical job
//! is reused), all or none within the study queue's capacity.

use super::*;

impl Pool {
    /// [`Pool::submit_study`] on a shared store.
    fn submit_study_shared(
        &self,
        points: &[(String, usize)],
        solver_version: &str,
        client: &Client,
    ) -> Result<Vec<Submitted>, SubmitError> {
        let sh = &self.shared;
        if self.is_closed() {
            return Err(SubmitError::ShuttingDown);
        }
        let waiting = sh.store.count_queued(None, true)?;
        let mut missing = 0usize;
        for (i, (canonical, _)) in points.iter().enumerate() {
            let repeated = points[..i].iter().any(|(c, _)| c == canonical);
            if !repeated
                && sh
                    .store
                    .find_identical(canonical, solver_version)?
                    .is_none()
            {
                missing += 1;
            }
        }
        if waiting + missing > sh.study_capacity {
            return Err(SubmitError::Full(waiting));
        }
        let mut out = Vec::with_capacity(points.len());
        for (canonical, points_total) in points {
            let id = new_id(&sh.id_counter);
            let (record, new) = sh.store.insert_unless_identical(
                &id,
                canonical,
                solver_version,
                *points_total,
                &client.id,
                None,
            )?;
            out.push(if new {
                Submitted::New(record)
            } else {
                Submitted::Existing(record)
            });
        }
        sh.work.notify_all();
        Ok(out)
    }

    /// Queues the points of a study (canonical JSON and spin points of each) for `client`,
    /// each as [`Pool::submit`] would (an identical job is reused), all under one lock: either
    /// every new point fits the study queue (`--study-queue-capacity` waiting study points in
    /// all) or none is queued. The per-client quota and `--queue-capacity` count single
    /// submissions only; a study is bounded by `--max-study-points` and its summed cost.
    /// Blocking (SQLite).
    pub fn submit_study(
        &self,
        points: &[(String, usize)],
        solver_version: &str,
        client: &Client,
    ) -> Result<Vec<Submitted>, SubmitError> {
        let sh = &self.shared;
        sh.store.check_identity()?;
        if sh.store.is_shared() {
            return self.submit_study_shared(points, solver_version, client);
        }
        let mut st = lock(&sh.state);
        if st.closed {
            return Err(SubmitError::ShuttingDown);
        }
        let mut found = Vec::with_capacity(points.len());
        let mut new = 0usize;
        for (canonical, _) in points {
            // Two identical points of one study are one job too.
            let earlier = points
                .iter()
                .take(found.len())
                .position(|(c, _)| c == canonical);
            let existing = match earlier {
                Some(_) => None,
                None => sh.store.find_identical(canonical, solver_version)?,
            };
            if existing.is_none() && earlier.is_none() {
                new += 1;
            }
            found.push((existing, earlier));
        }
        let waiting = st.queued.iter().filter(|j| j.in_study).count();
        if waiting + new > sh.study_capacity {
            return Err(SubmitError::Full(waiting));
        }
        let mut out: Vec<Submitted> = Vec::with_capacity(points.len());
        for ((canonical, points_total), (existing, earlier)) in points.iter().zip(found) {
            if let Some(i) = earlier {
                let rec = match &out[i] {
                    Submitted::New(r) | Submitted::Existing(r) => r.clone(),
                };
                out.push(Submitted::Existing(rec));
                continue;
            }
            if let Some(rec) = existing {
                out.push(Submitted::Existing(rec));
                continue;
            }
            let record = loop {
                let id = new_id(&sh.id_counter);
                if sh.store.get(&id)?.is_none() {
                    break sh.store.insert(
                        &id,
                        canonical,
                        solver_version,
                        *points_total,
                        &client.id,
                        None,
                    )?;
                }
            };
            let live = LiveJob::new(&record.id, *points_total, &client.id, true);
            st.live.insert(record.id.clone(), live.clone());
            st.queued.push_back(live);
            out.push(Submitted::New(record));
        }
        drop(st);
        sh.work.notify_all();
        Ok(out)
    }
}
