//! `GET /v1/analyses/{id}/events`: server-sent progress events.

use super::jobs::{job_status, record};
use super::{shutting_down, AppState};
use crate::service::dto::{JobStatus, ProgressEvent};
use crate::service::problem::{ApiError, Problem};
use crate::service::queue::LiveState;
use axum::extract::{Path, State};
use axum::response::sse::{Event, KeepAlive, Sse};
use futures_util::stream::{self, Stream, StreamExt};
use std::convert::Infallible;
use tokio_stream::wrappers::WatchStream;

/// Server-sent events of an analysis: a `status` event (the job) first, then `progress`
/// events as spin points finish, then a final `status` event; the stream then ends.
#[utoipa::path(
    get,
    path = "/v1/analyses/{id}/events",
    tag = "analyses",
    params(("id" = String, Path, description = "Job id")),
    responses(
        (status = 200, description = "`text/event-stream`: `event: status` (data: a JobStatus), `event: progress` (data: a ProgressEvent), ..., `event: status` (final)", content_type = "text/event-stream", body = ProgressEvent),
        (status = 404, description = "No such job", body = Problem, content_type = "application/problem+json"),
    )
)]
pub async fn events(
    State(ctx): State<AppState>,
    Path(id): Path<String>,
) -> Result<Sse<impl Stream<Item = Result<Event, Infallible>>>, ApiError> {
    // Subscribe before reading the store, so no transition is missed in between.
    let live = ctx.pool.live(&id);
    let rx = live.as_ref().map(|l| l.subscribe());
    drop(live);
    let rec = record(&ctx, &id).await?;
    let first = status_event(&job_status(&ctx, &rec));
    let terminal = rec.state.is_terminal();
    let progress = match (rx, terminal) {
        (Some(rx), false) => WatchStream::new(rx)
            .take_while(|s: &LiveState| {
                let go = !s.state.is_terminal();
                async move { go }
            })
            .map(|s| {
                let ev = ProgressEvent {
                    status: s.state,
                    points_done: s.points_done,
                    points_total: s.points_total,
                    spin_rad_s: s.spin_rad_s,
                };
                Ok(Event::default()
                    .event("progress")
                    .json_data(&ev)
                    .unwrap_or_else(|_| Event::default().event("progress")))
            })
            .boxed(),
        _ => stream::empty().boxed(),
    };
    let last = {
        let ctx = ctx.clone();
        let id = id.clone();
        stream::once(async move {
            match (terminal, record(&ctx, &id).await) {
                (true, _) => None,
                (false, Ok(rec)) => Some(Ok(status_event(&job_status(&ctx, &rec)))),
                (false, Err(_)) => None,
            }
        })
        .filter_map(|e| async move { e })
    };
    let stream = stream::once(async move { Ok(first) })
        .chain(progress)
        .chain(last)
        .take_until(shutting_down(ctx.shutdown.clone()));
    Ok(Sse::new(stream).keep_alive(KeepAlive::default()))
}

fn status_event(status: &JobStatus) -> Event {
    Event::default()
        .event("status")
        .json_data(status)
        .unwrap_or_else(|_| Event::default().event("status"))
}
