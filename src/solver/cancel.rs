//! Cooperative cancellation: the caller runs the solver inside [`scope`] with a check
//! function; the solver polls it between its steps ([`checkpoint`]) and stops with
//! [`EigenError::Interrupted`] when it answers true.
//!
//! The check lives in a thread-local for the duration of the scope, so that every stage can
//! poll it without threading a parameter through each signature; the solver runs its steps on
//! the calling thread (threaded linear algebra inside a step does not poll). The longest step
//! between two checkpoints is one sparse factorization, one Krylov-Schur restart cycle or one
//! dense QR of the residual basis; once cancelled, the Krylov operator is the identity, so a
//! running eigen-solve ends at once.

use super::linalg::EigenError;
use std::cell::RefCell;
use std::sync::Arc;

/// A shareable "should I stop?" question.
#[derive(Clone)]
pub struct Cancel(Option<Arc<dyn Fn() -> bool + Send + Sync>>);

impl std::fmt::Debug for Cancel {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "Cancel({})",
            if self.0.is_some() { "set" } else { "never" }
        )
    }
}

impl Default for Cancel {
    fn default() -> Self {
        Cancel::never()
    }
}

impl PartialEq for Cancel {
    /// Two cancels are equal when both never stop or both share one check.
    fn eq(&self, other: &Cancel) -> bool {
        match (&self.0, &other.0) {
            (None, None) => true,
            (Some(a), Some(b)) => Arc::ptr_eq(a, b),
            _ => false,
        }
    }
}

impl Cancel {
    /// Never stops.
    pub fn never() -> Cancel {
        Cancel(None)
    }

    /// Stops when `check` answers true.
    pub fn when(check: impl Fn() -> bool + Send + Sync + 'static) -> Cancel {
        Cancel(Some(Arc::new(check)))
    }

    /// Asks the check now.
    pub fn is_cancelled(&self) -> bool {
        self.0.as_ref().is_some_and(|c| c())
    }
}

thread_local! {
    static CURRENT: RefCell<Cancel> = RefCell::new(Cancel::never());
}

/// Runs `f` with `cancel` polled at the solver's checkpoints on this thread (the previous
/// check is restored afterwards, also on panic).
pub fn scope<R>(cancel: &Cancel, f: impl FnOnce() -> R) -> R {
    struct Restore(Option<Cancel>);
    impl Drop for Restore {
        fn drop(&mut self) {
            if let Some(prev) = self.0.take() {
                CURRENT.with(|c| *c.borrow_mut() = prev);
            }
        }
    }
    let prev = CURRENT.with(|c| c.replace(cancel.clone()));
    let _restore = Restore(Some(prev));
    f()
}

/// True when the current scope's check asks to stop.
pub fn requested() -> bool {
    CURRENT.with(|c| c.borrow().is_cancelled())
}

/// `Err(Interrupted)` when the current scope's check asks to stop.
pub fn checkpoint() -> Result<(), EigenError> {
    if requested() {
        Err(EigenError::Interrupted)
    } else {
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::sync::atomic::{AtomicBool, Ordering};

    #[test]
    fn checkpoints_see_the_scope_and_only_the_scope() {
        let flag = Arc::new(AtomicBool::new(false));
        let f = flag.clone();
        let cancel = Cancel::when(move || f.load(Ordering::SeqCst));
        assert!(checkpoint().is_ok());
        scope(&cancel, || {
            assert!(checkpoint().is_ok());
            flag.store(true, Ordering::SeqCst);
            assert!(matches!(checkpoint(), Err(EigenError::Interrupted)));
        });
        assert!(checkpoint().is_ok(), "restored after the scope");
    }
}
