//! The 42 simulator's flexible-body file (`boomcuf::export::flex42`) read back the way 42
//! reads it: a port of `InitFlexModes` in `Source/42init.c` (github ericstoneking/42), each
//! `fscanf` format emulated (`%[^\n]` takes at least one character, into an 80-character buffer;
//! a blank in the format skips every white space, newlines included; `%[\n]` then finds none
//! and stops the call, which 42 does not check). The values 42 would hold must be the modal
//! model's, and every line's comment must be one (`!`), or 42 would have read the next line as
//! it.

use boomcuf::analysis::modal::modal_model_of;
use boomcuf::analysis::{cubesat_preset, RunSettings};
use boomcuf::export::flex42::{flex_file_42, Flex42Error};

/// `fscanf` on a string.
struct Scan<'a> {
    s: &'a [u8],
    pos: usize,
}

impl Scan<'_> {
    /// A blank in the format: every white space.
    fn blank(&mut self) {
        while self.pos < self.s.len() && self.s[self.pos].is_ascii_whitespace() {
            self.pos += 1;
        }
    }

    /// `%[^\n]` into `char junk[80]`: at least one character, at most 79 (42's buffer).
    fn rest_of_line(&mut self) -> String {
        let start = self.pos;
        while self.pos < self.s.len() && self.s[self.pos] != b'\n' {
            self.pos += 1;
        }
        assert!(self.pos > start, "%[^\\n] matched nothing at byte {start}");
        let text = String::from_utf8_lossy(&self.s[start..self.pos]).into_owned();
        assert!(text.len() < 80, "42's junk[80] overflows: {text:?}");
        text
    }

    /// `%ld` or `%lf` (they skip white space first).
    fn number(&mut self) -> f64 {
        self.blank();
        let start = self.pos;
        while self.pos < self.s.len()
            && (self.s[self.pos].is_ascii_alphanumeric() || b"+-.".contains(&self.s[self.pos]))
        {
            self.pos += 1;
        }
        let text = std::str::from_utf8(&self.s[start..self.pos]).expect("ascii");
        text.parse::<f64>()
            .unwrap_or_else(|_| panic!("not a number: {text:?} at byte {start}"))
    }

    fn integer(&mut self) -> usize {
        let v = self.number();
        assert!(v >= 0.0 && v.fract() == 0.0, "not a %ld: {v}");
        v as usize
    }

    /// `"%[^\n] %[\n]"`: a heading line.
    fn line(&mut self) -> String {
        let l = self.rest_of_line();
        self.blank();
        l
    }

    /// The `" %[^\n] %[\n]"` that ends a data line: its comment.
    fn comment(&mut self) {
        self.blank();
        let c = self.rest_of_line();
        assert!(
            c.starts_with('!'),
            "a data line's comment is not one: {c:?}"
        );
        self.blank();
    }
}

/// What `InitFlexModes` keeps of one body's file.
struct Flex {
    nf: usize,
    psi: Vec<(usize, usize, usize, f64)>,
    theta: Vec<(usize, usize, usize, f64)>,
    mf: Vec<Vec<f64>>,
    kf: Vec<Vec<f64>>,
    cf: Vec<Vec<f64>>,
    pf: Vec<[f64; 3]>,
    hf: Vec<[f64; 3]>,
}

/// The port of `InitFlexModes` (both passes), for a body with `nodes` analysis nodes.
fn read_42(text: &str, nodes: usize) -> Flex {
    let mut s = Scan {
        s: text.as_bytes(),
        pos: 0,
    };
    s.line();
    s.line();
    let nf = s.integer();
    s.comment();
    // Initial modal states.
    s.line();
    for _ in 0..nf {
        s.number();
        s.number();
        s.comment();
    }
    // Joint node shapes: PSI, THETA (node index Ig must be a joint: none here).
    s.line();
    for _ in 0..2 {
        s.line();
        let n = s.integer();
        s.comment();
        assert_eq!(n, 0, "joint node shapes");
    }
    // Analysis node shapes.
    s.line();
    let (mut psi, mut theta) = (Vec::new(), Vec::new());
    for pass in 0..2 {
        s.line();
        let n = s.integer();
        s.comment();
        for _ in 0..n {
            let (im, node, axis, v) = (s.integer(), s.integer(), s.integer(), s.number());
            s.comment();
            assert!(node < nodes && axis <= 2 && im < nf, "out of range");
            if pass == 0 {
                psi.push((im, node, axis, v));
            } else {
                theta.push((im, node, axis, v));
            }
        }
    }
    let matrix = |s: &mut Scan<'_>| -> Vec<Vec<f64>> {
        s.line();
        let n = s.integer();
        s.comment();
        let mut m = vec![vec![0.0; nf]; nf];
        for _ in 0..n {
            let (i, j, v) = (s.integer(), s.integer(), s.number());
            s.comment();
            assert!(i < nf && j < nf, "index out of range");
            m[i][j] = v;
        }
        m
    };
    let mf = matrix(&mut s);
    let kf = matrix(&mut s);
    let cf = matrix(&mut s);
    let vectors = |s: &mut Scan<'_>| -> Vec<[f64; 3]> {
        s.line();
        (0..nf)
            .map(|_| {
                let v = [s.number(), s.number(), s.number()];
                s.comment();
                v
            })
            .collect()
    };
    let pf = vectors(&mut s);
    let hf = vectors(&mut s);
    for _ in 0..2 {
        s.line();
        let n = s.integer();
        s.comment();
        assert_eq!(n, 0, "second-order modal integrals");
    }
    Flex {
        nf,
        psi,
        theta,
        mf,
        kf,
        cf,
        pf,
        hf,
    }
}

#[test]
fn the_cubesats_42_file_reads_back_as_42_reads_it() {
    let model = modal_model_of(&cubesat_preset(), 10.0, Some(4), &RunSettings::default())
        .expect("modal model");
    let text = flex_file_42(&model).expect("42 file");
    let flex = read_42(&text, model.booms.len());
    assert_eq!(flex.nf, 8);
    let coords: Vec<_> = model
        .booms
        .iter()
        .flat_map(|b| b.modes.iter().map(move |m| (b, m)))
        .collect();
    for (k, (b, m)) in coords.iter().enumerate() {
        assert_eq!(flex.mf[k][k], 1.0);
        // 42's frequency check: sqrt(Kf / Mf) is the mode's.
        let w = (flex.kf[k][k] / flex.mf[k][k]).sqrt();
        assert!((w / (2.0 * std::f64::consts::PI) - m.frequency_hz).abs() < 1e-12 * m.frequency_hz);
        assert_eq!(flex.pf[k], m.participation_translation_kg);
        assert_eq!(flex.hf[k], m.participation_rotation_kg_m);
        let damping = b.damping_kg_per_s.as_ref().expect("the preset is damped");
        let start: usize = model.booms[..b.index].iter().map(|x| x.modes.len()).sum();
        for (j, d) in damping[m.index - 1].iter().enumerate() {
            assert_eq!(flex.cf[k][start + j], *d);
        }
        for axis in 0..3 {
            let v = flex
                .psi
                .iter()
                .find(|(im, node, a, _)| *im == k && *node == b.index && *a == axis)
                .map_or(0.0, |e| e.3);
            assert_eq!(v, m.tip_shape_m_per_m[axis]);
            let r = flex
                .theta
                .iter()
                .find(|(im, node, a, _)| *im == k && *node == b.index && *a == axis)
                .map_or(0.0, |e| e.3);
            let want = m
                .tip_rotation_rad_per_m
                .expect("the preset has tip sensors");
            assert_eq!(r, want[axis]);
        }
    }
    // Booms couple only through the hub: no entry across boom blocks.
    assert_eq!(flex.kf[0][4], 0.0);
    assert_eq!(flex.mf[3][4], 0.0);
    println!("{text}");
}

#[test]
fn a_divergent_mode_is_refused_naming_the_spin() {
    let mut model = modal_model_of(&cubesat_preset(), 10.0, Some(2), &RunSettings::default())
        .expect("modal model");
    model.booms[1].modes[1].eigenvalue_rad2_per_s2 = -1.0;
    match flex_file_42(&model) {
        Err(
            e @ Flex42Error::Divergent {
                boom: 1, mode: 2, ..
            },
        ) => {
            assert!(e.to_string().contains("spin"), "{e}")
        }
        other => panic!("{other:?}"),
    }
}
