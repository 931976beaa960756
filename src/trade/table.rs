//! A study's table: one row per point with its parameter values and the chosen outputs read
//! from its result; written as JSON (the types here) or CSV ([`csv`]).

use super::expand::sweep_index;
use super::spec::StudyOutputs;
use crate::analysis::result::SatelliteResult;
use crate::analysis::AnalysisResult;
use crate::export::csv_quote::csv_field;
use serde::{Deserialize, Serialize};
use serde_json::Value;
use utoipa::ToSchema;

/// The lowest frequencies at one spin rate.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, ToSchema)]
pub struct SpinFrequencies {
    /// The sweep's spin rate [rad/s].
    pub spin_rad_s: f64,
    /// The lowest `outputs.modes` frequencies there, ascending [Hz]; `null` for a mode whose
    /// frequency the result does not give as a number (after the known ones; never a 0), and
    /// shorter when the result has fewer modes there.
    #[schema(value_type = Vec<Option<f64>>)]
    pub frequencies_hz: Vec<Option<f64>>,
    /// The class of each of those modes (`bending-z 1`: its dominant class and ordinal, as
    /// the result labels it), in the same order; empty where the frequency is unknown (and in
    /// tables of points stored before labels were reported).
    #[serde(default)]
    pub labels: Vec<String>,
}

/// The first crossing of one engine order.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, ToSchema)]
pub struct EngineOrderCrossing {
    pub engine_order: u32,
    /// The lowest spin rate at which a branch crosses `engine_order x spin`; `null`: none in
    /// the sweep [rad/s].
    pub spin_rad_s: Option<f64>,
    /// The branch that crosses there (its label, `bending-z 1 (100 % bending-z)`) and the
    /// frequency of the crossing [Hz]; absent with no crossing (and in tables of points
    /// stored before they were reported).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub branch_label: Option<String>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub frequency_hz: Option<f64>,
}

/// The outputs of one succeeded point.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, ToSchema)]
pub struct PointOutputs {
    /// One entry per `outputs.frequencies_at_spin_rad_s`.
    pub frequencies: Vec<SpinFrequencies>,
    /// Every divergence speed found, ascending [rad/s] (when `outputs.divergence`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub divergence_rad_s: Option<Vec<f64>>,
    /// The first crossing of each engine order the point's analysis asked for (when
    /// `outputs.crossings`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub first_crossings: Option<Vec<EngineOrderCrossing>>,
    /// The whole satellite, when the point's request has one (docs/satellite.md): its
    /// stability verdict and, at each `outputs.frequencies_at_spin_rad_s`, its nutation and
    /// its lowest coupled modes (the `frequencies` above are then the first boom clamped).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub satellite: Option<SatelliteOutputs>,
}

/// A satellite point's verdict and coupled frequencies.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, ToSchema)]
pub struct SatelliteOutputs {
    /// `stable` or `unstable`, and the rule that decided (`undamped` or `energy_sink`).
    pub verdict: String,
    pub rule: String,
    /// The lowest spin rate judged unstable [rad/s]; `null`: none.
    pub first_unstable_spin_rad_s: Option<f64>,
    /// One entry per `outputs.frequencies_at_spin_rad_s`.
    pub at_spin: Vec<SatelliteAtSpin>,
}

/// The satellite at one spin rate of the table.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, ToSchema)]
pub struct SatelliteAtSpin {
    /// The sweep's spin rate [rad/s].
    pub spin_rad_s: f64,
    /// The nutation in the spinning frame [Hz] and, with damping, its damped `Re(lambda)`
    /// [1/s] (positive: it grows); `null` at rest, with a prescribed spin or without damping.
    pub nutation_hz: Option<f64>,
    pub nutation_real_part_per_s: Option<f64>,
    /// The lowest `outputs.modes` coupled boom modes, ascending [Hz].
    #[schema(value_type = Vec<Option<f64>>)]
    pub frequencies_hz: Vec<Option<f64>>,
    /// Their classes on the boom that moves most (`bending-z 1`), in the same order; empty
    /// where not known.
    #[serde(default)]
    pub labels: Vec<String>,
}

/// One point of the table.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, ToSchema)]
pub struct StudyRow {
    /// The point's index.
    pub index: usize,
    /// The point's value of each parameter, by name.
    #[schema(value_type = Object)]
    pub parameters: serde_json::Map<String, Value>,
    /// The analysis job of this point.
    pub job_id: String,
    /// The job's status: `queued`, `running`, `succeeded`, `failed` or `cancelled`.
    pub status: String,
    /// The outputs, once the job has succeeded.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub outputs: Option<PointOutputs>,
    /// Why the job failed.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub error: Option<String>,
}

/// The whole table.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, ToSchema)]
pub struct StudyTable {
    /// The parameters' names, in column order.
    pub parameters: Vec<String>,
    /// What the rows report.
    pub outputs: StudyOutputs,
    pub rows: Vec<StudyRow>,
}

/// The chosen outputs of a succeeded point whose analysis asked for `engine_orders`
/// (`output.engine_orders`). A rate with no sweep point in the result gives no frequencies
/// (the study is validated so that every rate is on every point's sweep).
pub fn row_outputs(
    outputs: &StudyOutputs,
    engine_orders: &[u32],
    result: &AnalysisResult,
) -> PointOutputs {
    let rates: Vec<f64> = result.spin_points.iter().map(|p| p.spin_rad_s).collect();
    let frequencies = outputs
        .frequencies_at_spin_rad_s
        .iter()
        .map(|&w| {
            let point = sweep_index(&rates, w).and_then(|i| result.spin_points.get(i));
            let (frequencies_hz, labels) = lowest_known(
                point.into_iter().flat_map(|p| {
                    p.modes.iter().map(|m| {
                        (
                            m.frequency_hz,
                            format!("{} {}", m.class.dominant, m.class.ordinal),
                        )
                    })
                }),
                outputs.modes,
            );
            SpinFrequencies {
                spin_rad_s: sweep_index(&rates, w).map_or(w, |i| rates[i]),
                frequencies_hz,
                labels,
            }
        })
        .collect();
    let divergence_rad_s = outputs.divergence.then(|| {
        let mut d: Vec<f64> = result
            .critical_speeds
            .divergence
            .iter()
            .map(|d| d.spin_rad_s)
            .collect();
        d.sort_by(f64::total_cmp);
        d
    });
    let first_crossings = outputs
        .crossings
        .then(|| first_crossings(result, engine_orders));
    let satellite = result
        .satellite
        .as_ref()
        .map(|sat| satellite_outputs(outputs, sat));
    PointOutputs {
        frequencies,
        divergence_rad_s,
        first_crossings,
        satellite,
    }
}

/// The `count` lowest of the modes' `(frequency [Hz], label)`, a non-finite frequency as
/// unknown (`None`, last, with an empty label).
fn lowest_known(
    modes: impl Iterator<Item = (f64, String)>,
    count: usize,
) -> (Vec<Option<f64>>, Vec<String>) {
    let mut f: Vec<(Option<f64>, String)> = modes
        .map(|(x, label)| {
            let known = Some(x).filter(|x| x.is_finite());
            let label = if known.is_some() {
                label
            } else {
                String::new()
            };
            (known, label)
        })
        .collect();
    f.sort_by(|a, b| ascending_known_first(&a.0, &b.0));
    f.truncate(count);
    f.into_iter().unzip()
}

/// Significant figures of a number in the CSV (the JSON keeps every digit): six, past the
/// model's own accuracy (0.2 % against a solid-element model) and the sweep's tolerances.
const CSV_SIGNIFICANT_FIGURES: usize = 6;

/// A number's CSV cell, to [`CSV_SIGNIFICANT_FIGURES`]; empty when not known.
fn cell(v: Option<f64>) -> String {
    v.map_or_else(String::new, |x| {
        let rounded = format!("{:.*e}", CSV_SIGNIFICANT_FIGURES - 1, x);
        rounded.parse::<f64>().unwrap_or(x).to_string()
    })
}

/// Known frequencies ascending, then the unknown ones.
fn ascending_known_first(a: &Option<f64>, b: &Option<f64>) -> std::cmp::Ordering {
    match (a, b) {
        (Some(a), Some(b)) => a.total_cmp(b),
        (Some(_), None) => std::cmp::Ordering::Less,
        (None, Some(_)) => std::cmp::Ordering::Greater,
        (None, None) => std::cmp::Ordering::Equal,
    }
}

/// The table as CSV (RFC 4180, `\r\n` line ends): `index`, the parameters, `status`,
/// `job_id`, then `f{m}_hz_at_{w}_rad_s` and its `f{m}_label_at_{w}_rad_s` for each rate and
/// mode, `first_divergence_rad_s` and `divergence_count`, and `eo{n}_first_crossing_rad_s`
/// with its `eo{n}_first_crossing_branch` for every engine order of any row; when any row has
/// a satellite, `satellite_verdict`, `satellite_rule`, `satellite_first_unstable_rad_s` and
/// per rate `nutation_hz_at_{w}_rad_s`, `nutation_re_per_s_at_{w}_rad_s` and
/// `satellite_f{m}_hz_at_{w}_rad_s` with `satellite_f{m}_label_at_{w}_rad_s`. Numbers to
/// six significant figures. An empty cell: not (yet) known, or none.
pub fn csv(table: &StudyTable) -> String {
    let mut orders: Vec<u32> = table
        .rows
        .iter()
        .filter_map(|r| r.outputs.as_ref()?.first_crossings.as_ref())
        .flatten()
        .map(|c| c.engine_order)
        .collect();
    orders.sort_unstable();
    orders.dedup();
    let satellite = table
        .rows
        .iter()
        .any(|r| r.outputs.as_ref().is_some_and(|x| x.satellite.is_some()));
    let mut out = String::new();
    line(&mut out, &header(table, &orders, satellite));
    for r in &table.rows {
        line(&mut out, &row_cells(table, r, &orders, satellite));
    }
    out
}

/// The CSV's header (see [`csv`]): the engine orders crossed in some row, the satellite's
/// columns when a row has a satellite.
fn header(table: &StudyTable, orders: &[u32], satellite: bool) -> Vec<String> {
    let o = &table.outputs;
    let mut header: Vec<String> = vec!["index".into()];
    header.extend(table.parameters.iter().cloned());
    header.extend(["status".to_string(), "job_id".to_string()]);
    for w in &o.frequencies_at_spin_rad_s {
        for m in 1..=o.modes {
            header.push(format!("f{m}_hz_at_{w}_rad_s"));
            header.push(format!("f{m}_label_at_{w}_rad_s"));
        }
    }
    if o.divergence {
        header.extend(["first_divergence_rad_s".into(), "divergence_count".into()]);
    }
    if o.crossings {
        for n in orders {
            header.push(format!("eo{n}_first_crossing_rad_s"));
            header.push(format!("eo{n}_first_crossing_branch"));
        }
    }
    if satellite {
        header.extend([
            "satellite_verdict".to_string(),
            "satellite_rule".to_string(),
            "satellite_first_unstable_rad_s".to_string(),
        ]);
        for w in &o.frequencies_at_spin_rad_s {
            header.push(format!("nutation_hz_at_{w}_rad_s"));
            header.push(format!("nutation_re_per_s_at_{w}_rad_s"));
            for m in 1..=o.modes {
                header.push(format!("satellite_f{m}_hz_at_{w}_rad_s"));
                header.push(format!("satellite_f{m}_label_at_{w}_rad_s"));
            }
        }
    }
    header
}

/// One row's cells, in the order of [`header`]; empty where not (yet) known.
fn row_cells(table: &StudyTable, r: &StudyRow, orders: &[u32], satellite: bool) -> Vec<String> {
    let o = &table.outputs;
    let mut cells = vec![r.index.to_string()];
    for name in &table.parameters {
        cells.push(match r.parameters.get(name) {
            Some(Value::String(s)) => s.clone(),
            Some(v) => v.to_string(),
            None => String::new(),
        });
    }
    cells.extend([r.status.clone(), r.job_id.clone()]);
    let outs = r.outputs.as_ref();
    for k in 0..o.frequencies_at_spin_rad_s.len() {
        let at = outs.and_then(|x| x.frequencies.get(k));
        for m in 0..o.modes {
            cells.push(cell(at.and_then(|a| *a.frequencies_hz.get(m)?)));
            cells.push(label(at.map(|a| a.labels.as_slice()), m));
        }
    }
    if o.divergence {
        let d = outs.and_then(|x| x.divergence_rad_s.as_ref());
        cells.push(cell(d.and_then(|d| d.first().copied())));
        cells.push(d.map_or_else(String::new, |d| d.len().to_string()));
    }
    if o.crossings {
        for n in orders {
            let first = outs
                .and_then(|x| x.first_crossings.as_ref())
                .and_then(|c| c.iter().find(|c| c.engine_order == *n));
            cells.push(cell(first.and_then(|c| c.spin_rad_s)));
            cells.push(
                first
                    .and_then(|c| c.branch_label.clone())
                    .unwrap_or_default(),
            );
        }
    }
    if satellite {
        let sat = outs.and_then(|x| x.satellite.as_ref());
        cells.push(sat.map_or_else(String::new, |s| s.verdict.clone()));
        cells.push(sat.map_or_else(String::new, |s| s.rule.clone()));
        cells.push(cell(sat.and_then(|s| s.first_unstable_spin_rad_s)));
        for k in 0..o.frequencies_at_spin_rad_s.len() {
            let at = sat.and_then(|s| s.at_spin.get(k));
            cells.push(cell(at.and_then(|a| a.nutation_hz)));
            cells.push(cell(at.and_then(|a| a.nutation_real_part_per_s)));
            for m in 0..o.modes {
                cells.push(cell(at.and_then(|a| *a.frequencies_hz.get(m)?)));
                cells.push(label(at.map(|a| a.labels.as_slice()), m));
            }
        }
    }
    cells
}

/// The first crossing of each engine order: those the result has crossings of and those the
/// analysis asked for (without one: no spin rate).
fn first_crossings(result: &AnalysisResult, engine_orders: &[u32]) -> Vec<EngineOrderCrossing> {
    let mut orders: Vec<u32> = result
        .critical_speeds
        .resonances
        .iter()
        .map(|r| r.engine_order)
        .chain(engine_orders.iter().copied())
        .collect();
    orders.sort_unstable();
    orders.dedup();
    orders
        .into_iter()
        .map(|n| {
            let first = result
                .critical_speeds
                .resonances
                .iter()
                .filter(|r| r.engine_order == n)
                .min_by(|a, b| a.spin_rad_s.total_cmp(&b.spin_rad_s));
            EngineOrderCrossing {
                engine_order: n,
                spin_rad_s: first.map(|r| r.spin_rad_s),
                branch_label: first.map(|r| r.label.clone()),
                frequency_hz: first.map(|r| r.frequency_hz),
            }
        })
        .collect()
}

/// The satellite's outputs: its verdict and, at each chosen rate, its nutation and lowest
/// coupled modes.
fn satellite_outputs(outputs: &StudyOutputs, sat: &SatelliteResult) -> SatelliteOutputs {
    let rates: Vec<f64> = sat.spin_points.iter().map(|p| p.spin_rad_s).collect();
    SatelliteOutputs {
        verdict: sat.stability.verdict.to_string(),
        rule: sat.stability.rule.to_string(),
        first_unstable_spin_rad_s: sat.stability.first_unstable_spin_rad_s,
        at_spin: outputs
            .frequencies_at_spin_rad_s
            .iter()
            .map(|&w| {
                let point = sweep_index(&rates, w).and_then(|i| sat.spin_points.get(i));
                let (f, labels) = lowest_known(
                    point.into_iter().flat_map(|p| {
                        p.modes
                            .iter()
                            .map(|m| (m.frequency_hz, m.class.clone().unwrap_or_default()))
                    }),
                    outputs.modes,
                );
                SatelliteAtSpin {
                    spin_rad_s: point.map_or(w, |p| p.spin_rad_s),
                    nutation_hz: point.and_then(|p| Some(p.nutation.as_ref()?.frequency_hz)),
                    nutation_real_part_per_s: point.and_then(|p| p.damped_nutation_real_part_per_s),
                    frequencies_hz: f,
                    labels,
                }
            })
            .collect(),
    }
}

/// The label of mode `m` in `labels`; empty when not known.
fn label(labels: Option<&[String]>, m: usize) -> String {
    labels.and_then(|l| l.get(m)).cloned().unwrap_or_default()
}

fn line(out: &mut String, cells: &[String]) {
    let quoted: Vec<String> = cells.iter().map(|c| csv_field(c)).collect();
    out.push_str(&quoted.join(","));
    out.push_str("\r\n");
}

#[cfg(test)]
mod tests {
    use super::*;
    use serde_json::json;

    #[test]
    fn csv_quotes_and_leaves_unknown_cells_empty() {
        let table = StudyTable {
            parameters: vec!["grading".into(), "length_m".into()],
            outputs: StudyOutputs {
                frequencies_at_spin_rad_s: vec![0.0],
                modes: 2,
                divergence: true,
                crossings: true,
            },
            rows: vec![
                StudyRow {
                    index: 0,
                    parameters: json!({"grading": "a,b", "length_m": 1.5})
                        .as_object()
                        .unwrap()
                        .clone(),
                    job_id: "j0".into(),
                    status: "succeeded".into(),
                    outputs: Some(PointOutputs {
                        frequencies: vec![SpinFrequencies {
                            spin_rad_s: 0.0,
                            frequencies_hz: vec![Some(1.25), Some(3.123456789)],
                            labels: vec!["bending-z 1".into(), "torsion 1".into()],
                        }],
                        divergence_rad_s: Some(vec![]),
                        first_crossings: Some(vec![EngineOrderCrossing {
                            engine_order: 1,
                            spin_rad_s: Some(7.0),
                            branch_label: Some("torsion 1 (77 % torsion, 23 % bending-x)".into()),
                            frequency_hz: Some(1.1),
                        }]),
                        satellite: None,
                    }),
                    error: None,
                },
                StudyRow {
                    index: 1,
                    parameters: json!({"grading": "root", "length_m": 2})
                        .as_object()
                        .unwrap()
                        .clone(),
                    job_id: "j1".into(),
                    status: "queued".into(),
                    outputs: None,
                    error: None,
                },
            ],
        };
        assert_eq!(
            csv(&table),
            "index,grading,length_m,status,job_id,f1_hz_at_0_rad_s,f1_label_at_0_rad_s,\
             f2_hz_at_0_rad_s,f2_label_at_0_rad_s,first_divergence_rad_s,divergence_count,\
             eo1_first_crossing_rad_s,eo1_first_crossing_branch\r\n\
             0,\"a,b\",1.5,succeeded,j0,1.25,bending-z 1,3.12346,torsion 1,,0,7,\
             \"torsion 1 (77 % torsion, 23 % bending-x)\"\r\n\
             1,root,2,queued,j1,,,,,,,,\r\n"
        );
    }

    #[test]
    fn an_unknown_frequency_is_null_and_an_empty_cell_never_a_zero() {
        let outputs = StudyOutputs {
            frequencies_at_spin_rad_s: vec![0.0],
            modes: 3,
            divergence: false,
            crossings: false,
        };
        let request = crate::analysis::parse_request(
            r#"{"boom":{"length_m":1.0,"section":{"kind":"rectangle","width_m":0.01,"height_m":0.005}},"model":{"expansion":{"order":1},"elements":{"count":4}},"spin":{"from_rad_s":0,"to_rad_s":10,"steps":2},"output":{"modes":3}}"#,
        )
        .expect("the small request parses");
        let mut result = crate::analysis::run(&request).expect("the small model solves");
        let known = result.spin_points[0].modes[1].frequency_hz;
        let highest = result.spin_points[0].modes[2].frequency_hz;
        result.spin_points[0].modes[0].frequency_hz = f64::NAN;
        let out = row_outputs(&outputs, &[], &result);
        assert_eq!(
            out.frequencies[0].frequencies_hz,
            [Some(known), Some(highest), None]
        );
        // Each label beside its frequency, none for the unknown one.
        let label = |k: usize| {
            let c = &result.spin_points[0].modes[k].class;
            format!("{} {}", c.dominant, c.ordinal)
        };
        assert_eq!(
            out.frequencies[0].labels,
            [label(1), label(2), String::new()]
        );
        let json = serde_json::to_value(&out).expect("serializes");
        assert_eq!(json["frequencies"][0]["frequencies_hz"][2], Value::Null);
        let table = StudyTable {
            parameters: vec![],
            outputs,
            rows: vec![StudyRow {
                index: 0,
                parameters: serde_json::Map::new(),
                job_id: "j0".into(),
                status: "succeeded".into(),
                outputs: Some(out),
                error: None,
            }],
        };
        let six = |x: f64| cell(Some(x));
        assert_eq!(
            csv(&table).lines().nth(1),
            Some(
                format!(
                    "0,succeeded,j0,{},{},{},{},,",
                    six(known),
                    label(1),
                    six(highest),
                    label(2)
                )
                .as_str()
            )
        );
        assert_eq!(six(3.123456789), "3.12346");
        assert_eq!(six(1234567.8), "1234570");
        assert_eq!(six(0.000123456789), "0.000123457");
    }
}
