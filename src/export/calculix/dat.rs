//! Reading what ccx writes to its `.dat` file: the eigenvalue tables and the nodal forces the
//! static pass prints.

use super::{err, ExportError};

/// Frequencies read from a ccx `.dat` file.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct DatFrequencies {
    /// `*FREQUENCY` step: eigenvalues `omega^2` [rad^2/s^2] (negative: buckled) and the
    /// frequencies [Hz] (0 for a negative eigenvalue).
    pub eigenvalues_rad2_s2: Vec<f64>,
    pub undamped_hz: Vec<f64>,
    /// `*COMPLEX FREQUENCY, CORIOLIS` step: frequencies [Hz] in ascending order as printed.
    pub gyroscopic_hz: Vec<f64>,
}

impl DatFrequencies {
    /// The frequencies to compare: the gyroscopic ones if the deck had a complex step, else
    /// the undamped ones.
    pub fn best_hz(&self) -> &[f64] {
        if self.gyroscopic_hz.is_empty() {
            &self.undamped_hz
        } else {
            &self.gyroscopic_hz
        }
    }
}

/// Parses the eigenvalue tables of a ccx `.dat` file (the first `*FREQUENCY` table and the
/// first `*COMPLEX FREQUENCY` table).
pub fn parse_dat(text: &str) -> Result<DatFrequencies, ExportError> {
    let mut out = DatFrequencies::default();
    let lines: Vec<&str> = text.lines().collect();
    let mut i = 0;
    let (mut got_real, mut got_complex) = (false, false);
    while i < lines.len() {
        if !lines[i].contains("E I G E N V A L U E   O U T P U T") {
            i += 1;
            continue;
        }
        let (table, next) = eigenvalue_table(&lines, i + 1);
        if table.is_real && !got_real {
            for r in &table.rows {
                if r.len() < 5 {
                    return Err(err(".dat", format!("unexpected eigenvalue row {r:?}")));
                }
                out.eigenvalues_rad2_s2.push(r[1]);
                out.undamped_hz.push(if r[1] >= 0.0 { r[3] } else { 0.0 });
            }
            got_real = true;
        } else if !table.is_real && !got_complex {
            for r in &table.rows {
                out.gyroscopic_hz.push(r[2]);
            }
            got_complex = true;
        }
        i = next;
    }
    if !got_real {
        return Err(err(
            ".dat",
            "no eigenvalue table found (did ccx finish? see its output)",
        ));
    }
    Ok(out)
}

/// One eigenvalue table: its numeric rows (at least 4 numbers each).
struct EigenvalueTable {
    /// The `*FREQUENCY` table (its header has an EIGENVALUE column; the complex one not).
    is_real: bool,
    rows: Vec<Vec<f64>>,
}

/// The table whose header starts at `lines[start]`, and the index of the line after it.
fn eigenvalue_table(lines: &[&str], start: usize) -> (EigenvalueTable, usize) {
    let mut j = start;
    let mut is_real = false;
    let mut rows: Vec<Vec<f64>> = Vec::new();
    while j < lines.len() {
        let line = lines[j].trim();
        j += 1;
        if line.is_empty() {
            if rows.is_empty() {
                continue;
            }
            break;
        }
        let fields: Option<Vec<f64>> = line
            .split_whitespace()
            .map(|t| t.parse::<f64>().ok())
            .collect();
        match fields {
            Some(v) if v.len() >= 4 => rows.push(v),
            _ if rows.is_empty() => {
                if line.contains("EIGENVALUE") {
                    is_real = true;
                }
            }
            _ => break,
        }
    }
    (EigenvalueTable { is_real, rows }, j)
}

/// Nodal forces `RF` of the first `*NODE PRINT` force table in a `.dat` file.
pub fn parse_node_forces(text: &str) -> Result<Vec<(usize, [f64; 3])>, ExportError> {
    let start = text
        .find("forces (fx,fy,fz)")
        .ok_or_else(|| err(".dat", "no nodal force table (the static pass prints RF)"))?;
    let mut out = Vec::new();
    for line in text[start..].lines().skip(1) {
        let t = line.trim();
        if t.is_empty() {
            if out.is_empty() {
                continue;
            }
            break;
        }
        let v: Vec<&str> = t.split_whitespace().collect();
        let parsed = (v.len() == 4)
            .then(|| {
                let n = v[0].parse::<usize>().ok()?;
                let f = |k: usize| v[k].parse::<f64>().ok();
                Some((n, [f(1)?, f(2)?, f(3)?]))
            })
            .flatten();
        match parsed {
            Some(row) => out.push(row),
            None => break,
        }
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn dat_tables_are_parsed() {
        let dat = "
     E I G E N V A L U E   O U T P U T

 MODE NO    EIGENVALUE                       FREQUENCY
                                     REAL PART            IMAGINARY PART
                           (RAD/TIME)      (CYCLES/TIME     (RAD/TIME)

      1   0.1061488E+05   0.1030285E+03   0.1639750E+02   0.0000000E+00
      2  -0.1000000E+01   0.0000000E+00   0.0000000E+00   0.1000000E+01

     P A R T I C I P A T I O N   F A C T O R S

     E I G E N V A L U E   O U T P U T

 MODE NO                     FREQUENCY
                      REAL PART         IMAGINARY PART
             (RAD/TIME)   (CYCLES/TIME)   (RAD/TIME)

      1   0.1030285E+03   0.1639750E+02   0.1496199E-16
";
        let f = parse_dat(dat).expect("parse");
        assert_eq!(f.eigenvalues_rad2_s2, vec![0.1061488E+05, -1.0]);
        assert_eq!(f.undamped_hz, vec![0.1639750E+02, 0.0]);
        assert_eq!(f.gyroscopic_hz, vec![0.1639750E+02]);
        assert!(parse_dat("nothing").is_err());
    }
}
