//! The dashboard in a real browser: headless Chromium driven through chromedriver
//! (WebDriver, the `fantoccini` crate) against the real binary. A bad value shows its field
//! error from the problem's pointer; the preset goes through the form, the job page follows
//! it to the end, the Campbell diagram is drawn, hovering a point names it, clicking it opens
//! that mode and the mode view draws (non-blank, animated canvas); the job list shows it.
//!
//! Skipped when `chromium` or `chromedriver` is not on the PATH, unless
//! `BOOMCUF_REQUIRE_CHROMIUM=1` (set by `.ci/run`, which installs both). With
//! `BOOMCUF_SCREENSHOT_DIR=DIR` the job page is saved as `DIR/dashboard-job.png` (how
//! `docs/img/dashboard-job.png` was made).

mod support;

use fantoccini::actions::{InputSource, MouseActions, PointerAction, MOUSE_BUTTON_LEFT};
use fantoccini::{Client, ClientBuilder, Locator};
use serde_json::{json, Value};
use std::path::PathBuf;
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};
use support::*;

/// The flags Chromium runs with (headless, no sandbox for root in CI, nothing that calls
/// out to the network).
const CHROMIUM_FLAGS: &[&str] = &[
    "--headless",
    "--no-sandbox",
    "--disable-gpu",
    "--disable-background-networking",
    "--disable-component-update",
    "--disable-sync",
    "--no-first-run",
    "--window-size=1400,1100",
];
/// How long the page may take for each step (the analysis is a few seconds on 2 cores).
const STEP: Duration = Duration::from_secs(120);

fn on_path(name: &str) -> Option<PathBuf> {
    std::env::var_os("PATH").and_then(|paths| {
        std::env::split_paths(&paths)
            .map(|d| d.join(name))
            .find(|p| p.is_file())
    })
}

/// chromium and chromedriver, or `None` (skip) when either is missing and not required.
fn browser() -> Option<(PathBuf, PathBuf)> {
    let chromium = on_path("chromium").or_else(|| on_path("chromium-browser"));
    let driver = on_path("chromedriver");
    match (chromium, driver) {
        (Some(c), Some(d)) => Some((c, d)),
        _ if std::env::var("BOOMCUF_REQUIRE_CHROMIUM").as_deref() == Ok("1") => {
            panic!("BOOMCUF_REQUIRE_CHROMIUM=1 but chromium or chromedriver is not on the PATH")
        }
        _ => {
            eprintln!("skipped: chromium and chromedriver are not installed (apt-get install chromium chromium-driver)");
            None
        }
    }
}

/// chromedriver on a free local port; killed on drop.
struct Driver {
    child: Child,
    url: String,
}

impl Driver {
    fn start(path: &PathBuf) -> Driver {
        let port = std::net::TcpListener::bind("127.0.0.1:0")
            .and_then(|l| l.local_addr())
            .expect("a free port")
            .port();
        let child = Command::new(path)
            .arg(format!("--port={port}"))
            .stdin(Stdio::null())
            .stdout(Stdio::null())
            .stderr(Stdio::null())
            .spawn()
            .expect("start chromedriver");
        let url = format!("http://127.0.0.1:{port}");
        let t0 = Instant::now();
        while std::net::TcpStream::connect(("127.0.0.1", port)).is_err() {
            assert!(
                t0.elapsed() < Duration::from_secs(30),
                "chromedriver did not listen"
            );
            std::thread::sleep(Duration::from_millis(50));
        }
        Driver { child, url }
    }
}

impl Drop for Driver {
    fn drop(&mut self) {
        let _ = self.child.kill();
        let _ = self.child.wait();
    }
}

async fn session(driver: &Driver, chromium: &PathBuf, profile: &std::path::Path) -> Client {
    let mut args: Vec<String> = CHROMIUM_FLAGS.iter().map(|s| s.to_string()).collect();
    args.push(format!("--user-data-dir={}", profile.display()));
    let caps = json!({
        "browserName": "chrome",
        "goog:chromeOptions": {"binary": chromium, "args": args},
    });
    let serde_json::Value::Object(caps) = caps else {
        unreachable!("an object literal")
    };
    let connector = hyper_util::client::legacy::connect::HttpConnector::new();
    ClientBuilder::new(connector)
        .capabilities(caps)
        .connect(&driver.url)
        .await
        .expect("a WebDriver session")
}

/// A server with one worker, chromedriver and a browser session on the dashboard's form;
/// `None` when the browser is not installed (see the module's comment). The server, the
/// driver and the data directory live as long as this.
struct Dashboard {
    c: Client,
    server: Server,
    _driver: Driver,
    _dir: TestDir,
}

async fn open_dashboard() -> Option<Dashboard> {
    let (chromium, chromedriver) = browser()?;
    let dir = TestDir::new();
    let server = dir.start(&["--workers", "1"]);
    let driver = Driver::start(&chromedriver);
    let profile = dir.root.path().join("chromium-profile");
    let c = session(&driver, &chromium, &profile).await;
    c.goto(&server.url("/")).await.expect("open the dashboard");
    wait_css(&c, "#new-form").await;
    Some(Dashboard {
        c,
        server,
        _driver: driver,
        _dir: dir,
    })
}

async fn wait_css(c: &Client, css: &str) -> fantoccini::elements::Element {
    c.wait()
        .at_most(STEP)
        .for_element(Locator::Css(css))
        .await
        .unwrap_or_else(|e| panic!("no `{css}` within {STEP:?}: {e}"))
}

/// Clicks the form's submit button, waits for the job page and returns the job's id.
async fn submit_to_the_job_page(c: &Client) -> String {
    click_submit(c).await;
    wait_js(
        c,
        "return location.hash.startsWith('#/jobs/');",
        "on the job page",
    )
    .await;
    c.execute("return location.hash.slice(7);", vec![])
        .await
        .expect("id")
        .as_str()
        .expect("a string")
        .to_string()
}

/// Waits until `script` (a function body returning a value) returns true.
async fn wait_js(c: &Client, script: &str, what: &str) {
    let t0 = Instant::now();
    loop {
        let v = c.execute(script, vec![]).await.expect("script");
        if v == Value::Bool(true) {
            return;
        }
        assert!(t0.elapsed() < STEP, "not {what} within {STEP:?}");
        tokio::time::sleep(Duration::from_millis(100)).await;
    }
}

async fn click_submit(c: &Client) {
    c.find(Locator::Id("submit"))
        .await
        .expect("button")
        .click()
        .await
        .expect("submit");
}

async fn set_field(c: &Client, name: &str, value: &str) {
    let input = c
        .find(Locator::Css(&format!("#new-form input[name=\"{name}\"]")))
        .await
        .expect("field");
    input.clear().await.expect("clear");
    input.send_keys(value).await.expect("type");
}

/// Pixels of the mode canvas that are not its background, and a checksum of them.
const CANVAS_PIXELS: &str = "const c = document.querySelector('#mode-canvas');\
    const d = c.getContext('2d').getImageData(0, 0, c.width, c.height).data;\
    let n = 0, sum = 0;\
    for (let i = 0; i < d.length; i += 4) {\
      if (Math.abs(d[i] - 250) + Math.abs(d[i + 1] - 250) + Math.abs(d[i + 2] - 250) > 30) { n++; sum = (sum * 31 + d[i] + 7 * d[i + 2] + i) % 1000000007; }\
    }\
    return [n, sum, c.width * c.height];";

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn the_dashboard_runs_the_preset_and_shows_the_diagram_and_the_mode() {
    let Some(Dashboard {
        c,
        server,
        _driver,
        _dir,
    }) = open_dashboard().await
    else {
        return;
    };

    // A short sweep with few modes and a tip body, so that it runs in seconds.
    set_field(&c, "tip_mass_ratio", "1").await;
    set_field(&c, "spin_to", "20").await;
    set_field(&c, "spin_steps", "5").await;
    // A bad value first: the problem's pointer puts the message at the field.
    set_field(&c, "modes", "0").await;
    click_submit(&c).await;
    let err = wait_css(&c, ".field-error[data-pointer=\"/output/modes\"]").await;
    let message = err.text().await.expect("text");
    assert!(!message.is_empty(), "an empty field error");
    let modes = c
        .find(Locator::Css("#new-form input[name=\"modes\"]"))
        .await
        .expect("field");
    assert_eq!(
        modes.attr("aria-invalid").await.expect("attr").as_deref(),
        Some("true")
    );
    assert!(c
        .current_url()
        .await
        .expect("url")
        .fragment()
        .unwrap_or("")
        .is_empty());

    // Two fields that are not numbers: both marked at once, the message without a parser's
    // "line 1 column N".
    set_field(&c, "spin_to", "abc").await;
    set_field(&c, "spin_steps", "").await;
    click_submit(&c).await;
    wait_js(
        &c,
        "return !!document.querySelector('.field-error[data-pointer=\"/spin/to_rad_s\"]') && !!document.querySelector('.field-error[data-pointer=\"/spin/steps\"]') && !document.body.textContent.includes('column');",
        "both bad fields marked",
    )
    .await;
    set_field(&c, "spin_to", "20").await;
    set_field(&c, "spin_steps", "5").await;

    // The good value: the job page, its progress to the end.
    set_field(&c, "modes", "4").await;
    let id = submit_to_the_job_page(&c).await;
    wait_js(
        &c,
        "return document.querySelector('#job-status').textContent === 'succeeded';",
        "succeeded",
    )
    .await;
    let progress = c
        .execute(
            "const p = document.querySelector('#job-progress'); return [p.value, p.max];",
            vec![],
        )
        .await
        .expect("progress");
    assert_eq!(progress, json!([5, 5]), "the progress bar ends full");

    // The Campbell diagram: 4 curves; the critical-speed table is filled.
    wait_css(&c, "#campbell svg path.branch").await;
    let curves = c
        .find_all(Locator::Css("#campbell svg path.branch"))
        .await
        .expect("curves")
        .len();
    assert_eq!(curves, 4);
    let rows = c
        .find_all(Locator::Css("#critical tbody tr"))
        .await
        .expect("rows")
        .len();
    assert!(rows >= 1);

    // Hover and click the third point of the second branch (mode index from the result).
    let (_, result) = get_json(&client(), &server.url(&format!("/v1/analyses/{id}/result")));
    let branch = &result["branches"][1];
    let k = branch["mode_index"][2].as_u64().expect("mode index");
    let spin = result["spin_points"][2]["spin_rad_s"]
        .as_f64()
        .expect("spin");
    let f = branch["frequency_hz"][2].as_f64().expect("f");
    let at = c
        .execute(
            "const svg = document.querySelector('#campbell svg');\
             svg.scrollIntoView();\
             const n = (a) => parseFloat(svg.getAttribute('data-' + a));\
             const [spin, f] = arguments;\
             const x = n('plot-left') + (spin - n('spin-min')) / (n('spin-max') - n('spin-min')) * n('plot-width');\
             const y = n('plot-top') + n('plot-height') - (f - n('frequency-min-hz')) / (n('frequency-max-hz') - n('frequency-min-hz')) * n('plot-height');\
             const p = new DOMPoint(x, y).matrixTransform(svg.getScreenCTM());\
             return [p.x, p.y];",
            vec![json!(spin), json!(f)],
        )
        .await
        .expect("where the point is");
    let (x, y) = (at[0].as_f64().expect("x"), at[1].as_f64().expect("y"));
    let mouse = MouseActions::new("mouse".to_string()).then(PointerAction::MoveTo {
        duration: None,
        x: x.round(),
        y: y.round(),
    });
    c.perform_actions(mouse).await.expect("hover");
    wait_js(
        &c,
        "return !document.querySelector('#tooltip').hidden;",
        "showing the tooltip",
    )
    .await;
    let tip = c
        .find(Locator::Id("tooltip"))
        .await
        .expect("tooltip")
        .text()
        .await
        .expect("text");
    let label = branch["label"].as_str().expect("label");
    assert!(
        tip.contains("Hz") && tip.contains(label) && tip.contains("class"),
        "{tip}"
    );
    let click = MouseActions::new("mouse".to_string())
        .then(PointerAction::Down {
            button: MOUSE_BUTTON_LEFT,
        })
        .then(PointerAction::Up {
            button: MOUSE_BUTTON_LEFT,
        });
    c.perform_actions(click).await.expect("click");
    wait_js(
        &c,
        &format!(
            "const m = document.querySelector('#mode-canvas'); return m.getAttribute('data-mode') === '{k}' && m.getAttribute('data-spin') === '{spin}';"
        ),
        "showing the clicked mode",
    )
    .await;

    // The mode view draws: many non-background pixels, and they move.
    tokio::time::sleep(Duration::from_millis(300)).await;
    let a = c.execute(CANVAS_PIXELS, vec![]).await.expect("pixels");
    tokio::time::sleep(Duration::from_millis(400)).await;
    let b = c.execute(CANVAS_PIXELS, vec![]).await.expect("pixels");
    let (drawn, area) = (a[0].as_f64().expect("n"), a[2].as_f64().expect("area"));
    assert!(drawn > 0.01 * area, "the mode view is blank: {a}");
    assert_ne!(a[1], b[1], "the mode view is not animated: {a} then {b}");

    // Zoom: `+` narrows both axes about the centre (the server draws the new ranges), the
    // wheel zooms about the pointer, `reset` brings the automatic ranges back.
    const AXES: &str = "const s = document.querySelector('#campbell svg'); return [parseFloat(s.getAttribute('data-frequency-max-hz')), parseFloat(s.getAttribute('data-spin-max'))];";
    let whole = c.execute(AXES, vec![]).await.expect("axes");
    let (f1, s1) = (
        whole[0].as_f64().expect("f1"),
        whole[1].as_f64().expect("s1"),
    );
    c.execute("document.querySelector('#zoom-in').click();", vec![])
        .await
        .expect("zoom in");
    wait_js(
        &c,
        &format!(
            "const s = document.querySelector('#campbell svg'); return !!s && parseFloat(s.getAttribute('data-frequency-max-hz')) < {f1} && parseFloat(s.getAttribute('data-spin-max')) < {s1} && !document.querySelector('#zoom-reset').disabled;"
        ),
        "zooming in with the button",
    )
    .await;
    let zoomed = c.execute(AXES, vec![]).await.expect("axes");
    let zf1 = zoomed[0].as_f64().expect("f1");
    c.execute(
        "const s = document.querySelector('#campbell svg'); const r = s.getBoundingClientRect();\
         s.dispatchEvent(new WheelEvent('wheel', {deltaY: -100, clientX: r.left + r.width / 2, clientY: r.top + r.height / 2, bubbles: true, cancelable: true}));",
        vec![],
    )
    .await
    .expect("wheel");
    wait_js(
        &c,
        &format!(
            "const s = document.querySelector('#campbell svg'); return !!s && parseFloat(s.getAttribute('data-frequency-max-hz')) < {zf1};"
        ),
        "zooming in with the wheel",
    )
    .await;
    c.execute("document.querySelector('#zoom-reset').click();", vec![])
        .await
        .expect("reset");
    wait_js(
        &c,
        &format!(
            "const s = document.querySelector('#campbell svg'); return !!s && parseFloat(s.getAttribute('data-frequency-max-hz')) === {f1} && document.querySelector('#zoom-reset').disabled;"
        ),
        "the whole diagram again",
    )
    .await;

    if let Some(dir) = std::env::var_os("BOOMCUF_SCREENSHOT_DIR") {
        // The whole job page from its top, the pointer off the diagram (no tooltip).
        let away = MouseActions::new("mouse".to_string()).then(PointerAction::MoveTo {
            duration: None,
            x: 1.0,
            y: 1.0,
        });
        c.perform_actions(away).await.expect("move away");
        c.execute("window.scrollTo(0, 0);", vec![])
            .await
            .expect("scroll");
        tokio::time::sleep(Duration::from_millis(300)).await;
        let dir = PathBuf::from(dir);
        std::fs::create_dir_all(&dir).expect("screenshot directory");
        let png = c.screenshot().await.expect("screenshot");
        std::fs::write(dir.join("dashboard-job.png"), png).expect("write the screenshot");
        // The same job's diagram at the dashboard's tile size (docs/service.md, "Plots and
        // files"): the 480 x 320 picture alone, shot as its element (a window of that size
        // would crop it by the browser's scroll bars).
        c.goto(&server.url(&format!(
            "/v1/analyses/{id}/campbell.svg?width=480&height=320"
        )))
        .await
        .expect("the tile");
        tokio::time::sleep(Duration::from_millis(300)).await;
        let png = c
            .find(Locator::Css("svg"))
            .await
            .expect("the picture")
            .screenshot()
            .await
            .expect("screenshot");
        std::fs::write(dir.join("campbell-tile.png"), png).expect("write the tile");
    }

    // The job list shows the job, succeeded.
    c.goto(&server.url("/#/")).await.expect("home");
    wait_js(
        &c,
        &format!(
            "const r = document.querySelector('tr[data-job=\"{id}\"] .status'); return !!r && r.textContent === 'succeeded';"
        ),
        "listing the job as succeeded",
    )
    .await;
    c.close().await.expect("close the session");
}

/// The `cubesat` preset through the form: choosing it shows the satellite's fields (filled
/// from the preset), hides nothing the satellite needs, and the job page's table gets the
/// satellite's verdict and nutation rows.
#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn the_dashboard_runs_the_cubesat_preset_with_its_satellite_fields() {
    let Some(Dashboard {
        c,
        server,
        _driver,
        _dir,
    }) = open_dashboard().await
    else {
        return;
    };
    // The paper preset's form shows no satellite fields (a `display: grid` rule once showed
    // the hidden fieldset).
    wait_js(
        &c,
        "const f = document.querySelector('#satellite-fields'); return f.hidden && getComputedStyle(f).display === 'none';",
        "no satellite fields on the paper preset",
    )
    .await;
    c.execute(
        "const s = document.querySelector('#preset'); s.value = 'cubesat'; s.dispatchEvent(new Event('change'));",
        vec![],
    )
    .await
    .expect("choose the preset");
    wait_js(
        &c,
        "const f = document.querySelector('#satellite-fields'); return !f.hidden && getComputedStyle(f).display !== 'none' && document.querySelector('input[name=\"hub_mass_kg\"]').value === '4';",
        "the satellite's fields from the preset",
    )
    .await;
    // Four booms on three spin rates, four modes: seconds.
    set_field(&c, "boom_count", "4").await;
    set_field(&c, "spin_to", "20").await;
    set_field(&c, "spin_steps", "3").await;
    set_field(&c, "modes", "4").await;
    let id = submit_to_the_job_page(&c).await;
    wait_js(
        &c,
        "return document.querySelector('#job-status').textContent === 'succeeded';",
        "succeeded",
    )
    .await;
    wait_js(
        &c,
        "return [...document.querySelectorAll('#critical tbody tr td:first-child')].some((t) => t.textContent === 'satellite: stable');",
        "the satellite's verdict in the table",
    )
    .await;
    // The coupled satellite's diagram (not the clamped boom's), its rigid roots labelled, the
    // verdict shown prominently with its rule, and the mode view on the coupled model.
    wait_js(
        &c,
        "const s = document.querySelector('#campbell svg'); return !!s && s.getAttribute('data-model') === 'satellite' && [...s.querySelectorAll('text.branch-label')].some((t) => t.textContent.startsWith('nutation'));",
        "the coupled diagram with the nutation branch",
    )
    .await;
    wait_js(
        &c,
        "const v = document.querySelector('#verdict'); return !v.hidden && v.classList.contains('stable') && document.querySelector('#verdict-word').textContent === 'stable' && document.querySelector('#verdict-detail').textContent.includes('energy_sink rule') && document.querySelector('#verdict-detail').textContent.includes('time constant');",
        "the verdict banner",
    )
    .await;
    wait_js(
        &c,
        "const m = document.querySelector('#mode-canvas'); return m.getAttribute('data-model') === 'satellite';",
        "the coupled mode in the mode view",
    )
    .await;
    // The frequency table of the model shown: the coupled branches, the nutation among them.
    wait_js(
        &c,
        "const rows = [...document.querySelectorAll('#freq-table tbody tr td:first-child')].map((t) => t.textContent); return document.querySelector('#freq-caption').textContent.startsWith('coupled satellite') && rows.some((t) => t.startsWith('nutation')) && rows.some((t) => t.startsWith('bending-'));",
        "the coupled frequency table",
    )
    .await;
    // The comparison section is one choice away.
    c.execute(
        "const s = document.querySelector('#model'); s.value = 'clamped'; s.dispatchEvent(new Event('change'));",
        vec![],
    )
    .await
    .expect("choose the clamped comparison");
    wait_js(
        &c,
        "const s = document.querySelector('#campbell svg'); return !!s && s.getAttribute('data-model') === 'clamped';",
        "the clamped comparison's diagram",
    )
    .await;
    wait_js(
        &c,
        "return document.querySelector('#freq-caption').textContent.startsWith('clamped boom');",
        "the clamped comparison's frequency table",
    )
    .await;
    // The clamped boom seen from space: each mode's forward and backward parts drawn apart,
    // the SVG and the page's own points in the same frame.
    c.execute(
        "const s = document.querySelector('#frame'); s.value = 'inertial'; s.dispatchEvent(new Event('change'));",
        vec![],
    )
    .await
    .expect("choose the inertial frame");
    wait_js(
        &c,
        "const s = document.querySelector('#campbell svg'); return !!s && s.getAttribute('data-model') === 'clamped' && s.textContent.includes('inertial frame') && document.querySelector('#freq-caption').textContent.includes('inertial frame') && [...document.querySelectorAll('#freq-table tbody tr td:first-child')].some((t) => t.textContent.includes('forward'));",
        "the clamped comparison in the inertial frame",
    )
    .await;
    let (_, result) = get_json(&client(), &server.url(&format!("/v1/analyses/{id}/result")));
    assert_eq!(result["satellite"]["booms"], 4, "the form's boom count");
    assert!(result["satellite"]["spin_points"][2]["nutation"].is_object());
    let rows = c
        .find_all(Locator::Css("#critical tbody tr"))
        .await
        .expect("rows");
    let mut texts = Vec::new();
    for r in rows {
        texts.push(r.text().await.expect("text"));
    }
    assert!(
        texts.iter().any(|t| t.starts_with("satellite nutation")),
        "{texts:?}"
    );
    c.close().await.expect("close the session");
}
