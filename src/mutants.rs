//! Deliberate faults, compiled in only with `--features mutants`, that prove the parity tests
//! can fail (`ci/mutants.sh`).
//!
//! A release build never has this feature, so none of these branches exist there. With the
//! feature, the environment variable `RHEODEM_MUTANT` names at most one fault, read once per
//! process; unset or empty, the build computes exactly what the release build does.
//!
//! | `RHEODEM_MUTANT` | the fault | must fail |
//! |---|---|---|
//! | `twist_sign` | the twist lubrication coefficient has the wrong sign | `tests/pair_references.rs` |
//! | `roll_ulp` | the roll lubrication coefficient is one ulp larger | `tests/pair_references.rs` |
//! | `kn_1e-12` | the normal (contact) stiffness kn is 10⁻¹² larger, relatively | `tests/small_references.rs` |

use std::sync::OnceLock;

/// The faults `RHEODEM_MUTANT` may name.
pub const NAMES: [&str; 3] = ["twist_sign", "roll_ulp", "kn_1e-12"];

/// Whether `RHEODEM_MUTANT` names `fault`. An unknown name stops the process, so that a typo in
/// `ci/mutants.sh` cannot pass for a fault the tests missed.
pub fn is(fault: &str) -> bool {
    static ACTIVE: OnceLock<Option<String>> = OnceLock::new();
    let active = ACTIVE.get_or_init(|| {
        let v = std::env::var("RHEODEM_MUTANT")
            .ok()
            .filter(|v| !v.is_empty())?;
        assert!(
            NAMES.contains(&v.as_str()),
            "RHEODEM_MUTANT = {v:?} is not one of {NAMES:?}"
        );
        Some(v)
    });
    active.as_deref() == Some(fault)
}
