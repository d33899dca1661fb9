//! Two pieces of work on two threads where the machine has them, one after the other where it
//! has one core or none to spare (a `wasm32` game has no threads) or a thread cannot start.
//!
//! `INBETWEEN_THREADS=1` in the environment asks for the latter on any machine: both halves run
//! in turn on the calling thread, exactly as on `wasm32`. The variable is read at every call, so
//! a process may change it between calls (the benchmark does, to time one thread against two in
//! one run); any other value, or none, leaves the choice to the machine.

use std::ffi::OsStr;
use std::sync::Mutex;

/// The environment variable that, set to `1`, keeps [`join`] on the calling thread.
const THREADS_VAR: &str = "INBETWEEN_THREADS";

/// Whether `value` (of [`THREADS_VAR`]) asks for one thread.
fn one_thread_asked(value: Option<&OsStr>) -> bool {
    value.is_some_and(|v| v == "1")
}

/// Runs `a` on this thread and `b` on a scoped one, and returns both results. A panic in `b`
/// is resumed here, as if `b` had run on this thread.
pub(crate) fn join<A, B: Send>(a: impl FnOnce() -> A, b: impl FnOnce() -> B + Send) -> (A, B) {
    if one_thread_asked(std::env::var_os(THREADS_VAR).as_deref())
        || !std::thread::available_parallelism().is_ok_and(|n| n.get() > 1)
    {
        let a = a();
        return (a, b());
    }
    // `b` waits here until the thread takes it; if no thread starts, this thread runs it.
    let slot = Mutex::new(Some(b));
    let (a, from_thread) = std::thread::scope(|scope| {
        let spawned = std::thread::Builder::new().spawn_scoped(scope, || {
            let b = slot.lock().ok().and_then(|mut b| b.take());
            b.map(|b| b())
        });
        let a = a();
        let from_thread = match spawned {
            Ok(handle) => handle
                .join()
                .unwrap_or_else(|panic| std::panic::resume_unwind(panic)),
            Err(_) => None,
        };
        (a, from_thread)
    });
    let b = match (from_thread, slot.into_inner().ok().flatten()) {
        (Some(b), _) => b,
        (None, Some(b)) => b(),
        (None, None) => unreachable!("`b` is either taken by the thread or still here"),
    };
    (a, b)
}

#[cfg(test)]
mod tests {
    #[test]
    fn both_run_and_panics_propagate() {
        let (a, b) = super::join(|| 1 + 1, || "two".len());
        assert_eq!((a, b), (2, 3));
        let caught = std::panic::catch_unwind(|| super::join(|| 0, || panic!("in b")));
        assert!(caught.is_err());
    }

    #[test]
    fn only_one_asks_for_one_thread() {
        use std::ffi::OsStr;
        assert!(super::one_thread_asked(Some(OsStr::new("1"))));
        for other in ["", "0", "2", " 1", "one"] {
            assert!(!super::one_thread_asked(Some(OsStr::new(other))));
        }
        assert!(!super::one_thread_asked(None));
    }
}
