//! What a spinning system computes from `K_e` and `M` alone, shared between the systems of
//! one study that have the same ones: the configurations of a trade study or of the paper's
//! that differ only in the hub radius, the spin range or the prestress model (the paper's
//! four base radii per tip mass). Each entry holds, made on first use by whichever system
//! asks first (a second one waits instead of computing it again):
//!
//! * the symbolic and numeric Cholesky factorization of `K_e`;
//! * the undamped modes at rest (`K_e phi = w^2 M phi`, the reduced basis' first anchor);
//! * the coarser models' restrictions of `K_e` and `M` (the error estimate's,
//!   `coarse.rs`; `K_2` depends on the hub and is restricted per system).
//!
//! The non-rotating model itself (a pure function of its spec) and the factor of its `K_e`
//! (the consistent prestress' static solve) are shared between runs with the same spec
//! ([`RestShare::model`]), whatever their tip body.
//!
//! An entry is found by comparing the model's spec, `K_e` and `M` entry by entry (no hash
//! that could collide): a system is given only what it would have computed itself, bit for
//! bit, as long as every system of a share runs with the same parallelism (one
//! `RunSettings` per study). The share keeps at most `capacity` entries, the least recently
//! used dropped first; an entry of the paper's boom (TE 6, 20 B4, with its tip body) holds
//! 104 MB: its copies of `K_e` and `M` 44 MB, the factor's values 13 MB, the 14 modes 0.6 MB,
//! the two coarser models' `P`, `K_e` and `M` 47 MB (`RestShare::bytes`, printed by
//! `cargo run --release --example study_stages -- share`: the paper study's 3 entries and 2
//! models 425 MB; 426 MB while the entries also held `P^T`).

use super::coarse::CoarseRest;
use super::system::SpinningSystem;
use crate::solver::discretization::{BeamModel, ModelError, ModelSpec};
use crate::solver::linalg::cholesky::{CholeskyPattern, SparseCholesky};
use crate::solver::linalg::pencil::{EigenError, EigenMethod, EigenOptions, Modes};
use crate::solver::linalg::sparse::Csc;
use faer::Par;
use std::collections::VecDeque;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::{Arc, Mutex, MutexGuard};

/// The rest-state quantities of the systems of one study, shared (see the module doc).
pub struct RestShare {
    capacity: usize,
    budget_bytes: usize,
    entries: Mutex<VecDeque<Arc<RestEntry>>>,
    models: Mutex<VecDeque<Arc<SharedModel>>>,
}

/// A non-rotating model (a pure function of its spec), and the factor of its `K_e` for the
/// consistent prestress' static solve: held for the study when taken from a [`RestShare`]
/// ([`RestShare::model`]), made for each use when the model is a run's own
/// ([`SharedModel::own`], so that a job holds no second factor: `cost.rs`).
pub struct SharedModel {
    /// The model.
    pub model: BeamModel,
    keep_factor: bool,
    factor: Mutex<Option<Arc<SparseCholesky>>>,
    /// Bytes of the model's `K_e` and `M` and of the factor once kept (read without locks).
    held_bytes: AtomicUsize,
}

impl SharedModel {
    /// A run's own model: its factor is not kept.
    pub fn own(model: BeamModel) -> SharedModel {
        SharedModel {
            held_bytes: AtomicUsize::new(model_matrix_bytes(&model)),
            model,
            keep_factor: false,
            factor: Mutex::new(None),
        }
    }

    /// The Cholesky factor of the model's `K_e` (clamped root, no tip body).
    pub(crate) fn stiffness_factor(&self, par: Par) -> Result<Arc<SparseCholesky>, EigenError> {
        if !self.keep_factor {
            return Ok(Arc::new(SparseCholesky::new(&self.model.stiffness, par)?));
        }
        held_or_made(
            &self.factor,
            &self.held_bytes,
            |f| f.value_bytes(),
            || Ok(Arc::new(SparseCholesky::new(&self.model.stiffness, par)?)),
        )
    }
}

/// The value in `slot`, made by `make` (under the lock, so that a second caller waits for it)
/// and its `bytes` added to `held_bytes` when the slot is empty.
fn held_or_made<T: Clone>(
    slot: &Mutex<Option<T>>,
    held_bytes: &AtomicUsize,
    bytes: impl Fn(&T) -> usize,
    make: impl FnOnce() -> Result<T, EigenError>,
) -> Result<T, EigenError> {
    let mut held = lock(slot);
    if let Some(v) = held.as_ref() {
        return Ok(v.clone());
    }
    let v = make()?;
    held_bytes.fetch_add(bytes(&v), Ordering::Relaxed);
    *held = Some(v.clone());
    Ok(v)
}

impl std::fmt::Debug for RestShare {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "RestShare(capacity = {})", self.capacity)
    }
}

/// Bytes a share may hold before it drops its least recently used entries and models when a
/// new one comes in (what runs still use stays alive with them): 2 GB, eight of the paper
/// boom's entries, or two of a model of 30,000 DOFs; the machine this was sized on has 24 GiB.
pub const HELD_BYTES_BUDGET: usize = 2_000_000_000;

/// The eigen-solve options that decide the modes at rest (the parallelism aside).
#[derive(Clone, Copy, PartialEq)]
struct ModesKey {
    modes: usize,
    dense_limit: usize,
    force: Option<EigenMethod>,
}

/// One `K_e`, `M` pair and what was made from it.
pub(crate) struct RestEntry {
    spec: ModelSpec,
    stiffness: Csc,
    mass: Csc,
    pattern: Mutex<Option<CholeskyPattern>>,
    factor: Mutex<Option<Arc<SparseCholesky>>>,
    modes: Mutex<Vec<(ModesKey, Modes)>>,
    coarse: Mutex<Vec<Arc<CoarseRest>>>,
    /// Bytes held: the copies, and whatever was made since (read without locks).
    held_bytes: AtomicUsize,
}

/// A lock that a panicking holder left behind is still usable: every value behind these
/// locks is either complete or absent.
fn lock<T>(m: &Mutex<T>) -> MutexGuard<'_, T> {
    m.lock().unwrap_or_else(|poisoned| poisoned.into_inner())
}

fn same_matrix(a: &Csc, b: &Csc) -> bool {
    a.nrows() == b.nrows()
        && a.ncols() == b.ncols()
        && a.symbolic().col_ptr() == b.symbolic().col_ptr()
        && a.symbolic().row_idx() == b.symbolic().row_idx()
        && a.val() == b.val()
}

impl RestShare {
    /// A share keeping at most `capacity` (at least 1) `K_e`, `M` pairs and as many models,
    /// and dropping the least recently used when it holds more than [`HELD_BYTES_BUDGET`].
    pub fn new(capacity: usize) -> RestShare {
        RestShare {
            capacity: capacity.max(1),
            budget_bytes: HELD_BYTES_BUDGET,
            entries: Mutex::new(VecDeque::new()),
            models: Mutex::new(VecDeque::new()),
        }
    }

    /// The model of `spec`, built now (`true`) when the share has none.
    pub fn model(&self, spec: &ModelSpec) -> Result<(Arc<SharedModel>, bool), ModelError> {
        let entry_bytes = self.entry_bytes();
        let mut models = lock(&self.models);
        if let Some(i) = models.iter().position(|m| m.model.spec == *spec) {
            if let Some(m) = models.remove(i) {
                models.push_back(m.clone());
                return Ok((m, false));
            }
        }
        let model = BeamModel::build(spec)?;
        let m = Arc::new(SharedModel {
            held_bytes: AtomicUsize::new(model_matrix_bytes(&model)),
            model,
            keep_factor: true,
            factor: Mutex::new(None),
        });
        while models.len() >= self.capacity
            || (!models.is_empty() && entry_bytes + models_bytes(&models) > self.budget_bytes)
        {
            models.pop_front();
        }
        models.push_back(m.clone());
        Ok((m, true))
    }

    /// Entries held now.
    pub fn len(&self) -> usize {
        lock(&self.entries).len()
    }

    /// Bytes held by the entries (the copies of `K_e` and `M`, the factors, the modes and the
    /// coarser restrictions) and by the models' `K_e`, `M` and factors (symbolic
    /// factorizations and section data aside).
    pub fn bytes(&self) -> usize {
        self.entry_bytes() + self.model_bytes()
    }

    fn entry_bytes(&self) -> usize {
        entries_bytes(&lock(&self.entries))
    }

    fn model_bytes(&self) -> usize {
        models_bytes(&lock(&self.models))
    }

    /// Models held now.
    pub fn models(&self) -> usize {
        lock(&self.models).len()
    }

    /// Whether no entry is held.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// The entry of `sys`'s model, `K_e` and `M`, made (empty) when there is none.
    pub(crate) fn entry(&self, sys: &SpinningSystem<'_>) -> Arc<RestEntry> {
        let model_bytes = self.model_bytes();
        let mut entries = lock(&self.entries);
        let found = entries.iter().position(|e| {
            e.spec == sys.model.spec
                && same_matrix(&e.stiffness, &sys.stiffness)
                && same_matrix(&e.mass, &sys.mass)
        });
        if let Some(i) = found {
            if let Some(e) = entries.remove(i) {
                entries.push_back(e.clone());
                return e;
            }
        }
        let entry = Arc::new(RestEntry {
            held_bytes: AtomicUsize::new(matrix_bytes(&sys.stiffness) + matrix_bytes(&sys.mass)),
            spec: sys.model.spec.clone(),
            stiffness: sys.stiffness.clone(),
            mass: sys.mass.clone(),
            pattern: Mutex::new(None),
            factor: Mutex::new(None),
            modes: Mutex::new(Vec::new()),
            coarse: Mutex::new(Vec::new()),
        });
        while entries.len() >= self.capacity
            || (!entries.is_empty() && entries_bytes(&entries) + model_bytes > self.budget_bytes)
        {
            entries.pop_front();
        }
        entries.push_back(entry.clone());
        entry
    }
}

fn entries_bytes(entries: &VecDeque<Arc<RestEntry>>) -> usize {
    entries
        .iter()
        .map(|e| e.held_bytes.load(Ordering::Relaxed))
        .sum()
}

fn models_bytes(models: &VecDeque<Arc<SharedModel>>) -> usize {
    models
        .iter()
        .map(|m| m.held_bytes.load(Ordering::Relaxed))
        .sum()
}

fn model_matrix_bytes(model: &BeamModel) -> usize {
    matrix_bytes(&model.stiffness) + matrix_bytes(&model.mass)
}

/// Bytes of a sparse matrix's values and row indices.
pub(crate) fn matrix_bytes(a: &Csc) -> usize {
    a.compute_nnz() * (std::mem::size_of::<f64>() + std::mem::size_of::<usize>())
}

impl RestEntry {
    /// The symbolic factorization of `K_e`'s pattern.
    pub(crate) fn pattern(&self) -> Result<CholeskyPattern, EigenError> {
        // The symbolic structure is not counted (as in `RestShare::bytes`).
        held_or_made(
            &self.pattern,
            &self.held_bytes,
            |_| 0,
            || CholeskyPattern::new(&self.stiffness),
        )
    }

    /// The Cholesky factor of `K_e`, made by `make` on first use.
    pub(crate) fn factor(
        &self,
        make: impl FnOnce() -> Result<SparseCholesky, EigenError>,
    ) -> Result<Arc<SparseCholesky>, EigenError> {
        held_or_made(
            &self.factor,
            &self.held_bytes,
            |f| f.value_bytes(),
            || Ok(Arc::new(make()?)),
        )
    }

    /// The modes at rest for `opts`, made by `make` on first use.
    pub(crate) fn modes_at_rest(
        &self,
        opts: &EigenOptions,
        make: impl FnOnce() -> Result<Modes, EigenError>,
    ) -> Result<Modes, EigenError> {
        let key = ModesKey {
            modes: opts.modes,
            dense_limit: opts.dense_limit,
            force: opts.force,
        };
        let mut held = lock(&self.modes);
        if let Some((_, m)) = held.iter().find(|(k, _)| *k == key) {
            return Ok(m.clone());
        }
        let m = make()?;
        let bytes = m.vectors.nrows() * m.vectors.ncols() * std::mem::size_of::<f64>();
        self.held_bytes.fetch_add(bytes, Ordering::Relaxed);
        held.push((key, m.clone()));
        Ok(m)
    }

    /// The coarser restriction for which `same` holds, made by `make` on first use.
    pub(crate) fn coarse(
        &self,
        same: impl Fn(&CoarseRest) -> bool,
        make: impl FnOnce() -> Result<CoarseRest, EigenError>,
    ) -> Result<Arc<CoarseRest>, EigenError> {
        let mut held = lock(&self.coarse);
        if let Some(c) = held.iter().find(|c| same(c)) {
            return Ok(c.clone());
        }
        let c = Arc::new(make()?);
        self.held_bytes.fetch_add(c.bytes(), Ordering::Relaxed);
        held.push(c.clone());
        Ok(c)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::solver::discretization::Grading;
    use crate::solver::spinning::rigid_body::TipBody;
    use crate::solver::spinning::system::{Hub, Prestress, SpinSetup};

    fn setup(tip_kg: Option<f64>, base_radius_m: f64) -> SpinSetup {
        SpinSetup {
            hub: Hub {
                base_radius_m,
                ..Hub::default()
            },
            tip: tip_kg.map(|m| TipBody::cuboid(m, [0.02, 0.02, 0.02], [0.0; 3])),
            prestress: Prestress::Analytic,
        }
    }

    #[test]
    fn entries_are_found_by_their_matrices_and_the_oldest_is_dropped() {
        let share = RestShare::new(2);
        let (model, built) = share
            .model(&ModelSpec::paper_boom(2, 4, Grading::Root))
            .expect("model");
        assert!(built);
        let (again, built) = share
            .model(&ModelSpec::paper_boom(2, 4, Grading::Root))
            .expect("model");
        assert!(!built && Arc::ptr_eq(&model, &again));
        let system = |tip, r0| {
            SpinningSystem::assemble_shared(&model, &setup(tip, r0), Par::Seq).expect("system")
        };
        // Another base radius: the same K_e and M, the same entry.
        let a = share.entry(&system(Some(0.02), 0.0));
        let b = share.entry(&system(Some(0.02), 1.5));
        assert!(Arc::ptr_eq(&a, &b));
        // Another tip mass: another M.
        let c = share.entry(&system(Some(0.1), 0.0));
        assert!(!Arc::ptr_eq(&a, &c));
        assert_eq!(share.len(), 2);
        // A third pair drops the least recently used (the first).
        let d = share.entry(&system(None, 0.0));
        assert_eq!(share.len(), 2);
        let a2 = share.entry(&system(Some(0.02), 0.0));
        assert!(!Arc::ptr_eq(&a, &a2), "the first entry was dropped");
        assert!(Arc::ptr_eq(&share.entry(&system(None, 0.0)), &d));
        assert!(share.bytes() > 0);
    }
}
