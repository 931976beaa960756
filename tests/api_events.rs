//! Server-sent events are resumable: every event has an `id`, the stream a `retry:` hint, and
//! a reconnection with `Last-Event-ID` continues after what the client has seen; the final
//! status event always comes.

mod support;

use serde_json::Value;
use std::io::{BufRead, BufReader};
use std::time::Duration;
use support::*;

#[derive(Debug, Clone)]
struct Ev {
    id: String,
    event: String,
    data: Value,
    retry_ms: Option<u64>,
}

/// Reads events until `stop` says so or the stream ends.
fn read_events(
    c: &reqwest::blocking::Client,
    url: &str,
    last_event_id: Option<&str>,
    stop: impl Fn(&[Ev]) -> bool,
) -> Vec<Ev> {
    let mut req = c.get(url);
    if let Some(id) = last_event_id {
        req = req.header("last-event-id", id);
    }
    let r = req.send().unwrap();
    assert_eq!(r.status().as_u16(), 200);
    let mut out = Vec::new();
    let mut cur = Ev {
        id: String::new(),
        event: String::new(),
        data: Value::Null,
        retry_ms: None,
    };
    for line in BufReader::new(r).lines() {
        let line = line.unwrap();
        if line.is_empty() {
            if !cur.event.is_empty() {
                out.push(cur.clone());
                if stop(&out) {
                    break;
                }
            }
            cur.event.clear();
            cur.retry_ms = None;
        } else if let Some(v) = line.strip_prefix("id: ") {
            cur.id = v.to_string();
        } else if let Some(v) = line.strip_prefix("event: ") {
            cur.event = v.to_string();
        } else if let Some(v) = line.strip_prefix("data: ") {
            cur.data = serde_json::from_str(v).unwrap();
        } else if let Some(v) = line.strip_prefix("retry: ") {
            cur.retry_ms = v.parse().ok();
        }
    }
    out
}

/// `attempt-points_done-phase`, compared as numbers.
fn position(id: &str) -> (u64, u64, u64) {
    let parts: Vec<u64> = id
        .split('-')
        .map(|x| x.parse().unwrap_or_else(|_| panic!("bad id `{id}`")))
        .collect();
    assert_eq!(parts.len(), 3, "bad id `{id}`");
    (parts[0], parts[1], parts[2])
}

/// Defect: the stream had no `id:` or `retry:` lines, so a client that lost the connection
/// started over (or missed the end).
#[test]
fn events_carry_ids_and_resume_after_the_last_one_seen() {
    let dir = TestDir::new();
    let s = dir.start(&["--workers", "1"]);
    let c = client();
    let (_, job) = submit(&c, &s, &long(700));
    let id = job["id"].as_str().unwrap().to_string();
    let url = s.url(&format!("/v1/analyses/{id}/events"));

    // First connection: the status, then progress; dropped after three progress events.
    let seen = read_events(&c, &url, None, |evs| {
        evs.iter().filter(|e| e.event == "progress").count() >= 3
    });
    assert_eq!(seen[0].event, "status");
    assert!(seen[0].retry_ms.is_some_and(|ms| ms > 0), "{seen:?}");
    for e in &seen {
        position(&e.id);
    }
    let progress: Vec<&Ev> = seen.iter().filter(|e| e.event == "progress").collect();
    assert!(progress
        .windows(2)
        .all(|w| position(&w[0].id) < position(&w[1].id)));
    let last = seen.last().unwrap();
    assert_eq!(
        position(&last.id).1,
        last.data["points_done"].as_u64().unwrap()
    );
    // A running job's progress names its phase and the time left; the id's third number is
    // the phase's place (model 0, basis 1, sweep 2, ...).
    let phases = [
        "model",
        "basis",
        "sweep",
        "critical_speeds",
        "error_estimate",
        "shapes",
        "satellite",
    ];
    for e in &progress {
        let phase = e.data["phase"].as_str().expect("phase");
        let at = phases.iter().position(|p| *p == phase).expect("a phase") as u64;
        assert_eq!(position(&e.id).2, at, "{e:?}");
        assert!(
            e.data["seconds_left"].as_f64().is_some_and(|s| s >= 0.0),
            "{e:?}"
        );
    }

    // Reconnect: no repeated status, only later progress.
    let resumed = read_events(&c, &url, Some(&last.id), |evs| evs.len() >= 2);
    assert!(resumed.iter().all(|e| e.event == "progress"), "{resumed:?}");
    assert!(position(&resumed[0].id) > position(&last.id), "{resumed:?}");

    // Cancel while a resumed stream is open: it ends with the final status.
    let cancel_later = {
        let c = c.clone();
        let s_url = s.url(&format!("/v1/analyses/{id}"));
        std::thread::spawn(move || {
            std::thread::sleep(Duration::from_millis(200));
            c.delete(s_url).send().unwrap();
        })
    };
    let rest = read_events(&c, &url, Some(&resumed[1].id), |_| false);
    cancel_later.join().unwrap();
    let fin = rest.last().unwrap();
    assert_eq!(fin.event, "status", "{rest:?}");
    assert_eq!(fin.data["status"], "cancelled");
    // The final status is past every phase: its id is above every progress event's.
    assert_eq!(position(&fin.id).2, 7, "{fin:?}");
    assert!(
        rest.iter().all(|e| position(&e.id) <= position(&fin.id)),
        "{rest:?}"
    );

    // After the end, a reconnection with the last id gets the final status only.
    let again = read_events(&c, &url, Some(&fin.id), |_| false);
    assert_eq!(again.len(), 1, "{again:?}");
    assert_eq!(again[0].event, "status");
    assert_eq!(again[0].data["status"], "cancelled");

    // A malformed Last-Event-ID is a problem naming the header.
    let r = c
        .get(&url)
        .header("last-event-id", "yesterday")
        .send()
        .unwrap();
    let p = expect_problem(r, 400);
    assert_eq!(pointers(&p), ["/header/last-event-id"]);
}

#[test]
fn the_openapi_document_describes_the_event_stream() {
    let doc: Value = serde_json::from_str(&boomcuf::service::openapi::document().unwrap()).unwrap();
    let op = &doc["paths"]["/v1/analyses/{id}/events"]["get"];
    let ok = &op["responses"]["200"];
    let text = ok["description"].as_str().unwrap();
    assert!(
        text.contains("JobStatus") && text.contains("ProgressEvent"),
        "{text}"
    );
    assert!(
        text.contains("Last-Event-ID") && text.contains("retry"),
        "{text}"
    );
    let one_of = &ok["content"]["text/event-stream"]["schema"]["oneOf"];
    // One event object per kind: its name, and its data as JSON of the event's schema.
    let events: Vec<(&str, &str)> = one_of
        .as_array()
        .unwrap_or_else(|| panic!("{ok}"))
        .iter()
        .map(|s| {
            let p = &s["properties"];
            assert_eq!(p["data"]["contentMediaType"], "application/json", "{s}");
            (
                p["event"]["const"].as_str().unwrap(),
                p["data"]["contentSchema"]["$ref"].as_str().unwrap(),
            )
        })
        .collect();
    assert_eq!(
        events,
        [
            ("status", "#/components/schemas/JobStatus"),
            ("progress", "#/components/schemas/ProgressEvent")
        ]
    );
    let params = op["parameters"].as_array().unwrap();
    assert!(params
        .iter()
        .any(|p| p["name"] == "Last-Event-ID" && p["in"] == "header"));
}
