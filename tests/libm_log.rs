//! The batch step's logarithm is glibc's bit for bit (`rheodem::law::libm_log`).
//!
//! On x86_64 with FMA, Debian 12's glibc resolves `log` to its FMA variant, which
//! `libm_log::ln_main` replicates: the start-up check passes, and so does a much larger one over
//! every exponent the law can meet and random mantissas. On a processor without FMA (or another
//! architecture) glibc's generic `log` is in use and the replica does not apply: the test then
//! reports itself **ignored**, with the reason, instead of passing without checking anything.

use libtest_mimic::{Arguments, Trial};
use rheodem::law::libm_log::{ln_main, matches_libm, on_main_path};

/// Why the check cannot run on this machine, if it cannot.
fn cannot_run() -> Option<&'static str> {
    #[cfg(target_arch = "x86_64")]
    {
        if std::arch::is_x86_feature_detected!("fma") {
            None
        } else {
            Some("no FMA on this processor: glibc's generic log is in use, not the one replicated")
        }
    }
    #[cfg(not(target_arch = "x86_64"))]
    {
        Some("not x86_64: the replica is of glibc's x86_64 FMA log")
    }
}

fn replica_is_bitwise_glibc() -> Result<(), libtest_mimic::Failed> {
    if !matches_libm() {
        return Err(
            "ln_main differs from f64::ln: not Debian 12's glibc? (the batch step then calls f64::ln)"
                .into(),
        );
    }
    let mut state = 0x2545_f491_4f6c_dd1du64;
    let mut checked = 0;
    for _ in 0..2_000_000 {
        state ^= state << 13;
        state ^= state >> 7;
        state ^= state << 17;
        // Exponents 2^-60 .. 2^60, any mantissa.
        let e = 1023 - 60 + (state >> 57) % 121;
        let x = f64::from_bits(e << 52 | (state & ((1 << 52) - 1)));
        if on_main_path(x) {
            if ln_main(x).to_bits() != x.ln().to_bits() {
                return Err(
                    format!("ln({x:e}): replica {:e}, glibc {:e}", ln_main(x), x.ln()).into(),
                );
            }
            checked += 1;
        }
    }
    if checked <= 1_900_000 {
        return Err(format!("only {checked} inputs on the main path").into());
    }
    Ok(())
}

fn main() {
    let args = Arguments::from_args();
    let reason = cannot_run();
    if let Some(why) = reason {
        eprintln!("libm_log::replica_is_bitwise_glibc ignored: {why}");
    }
    let trial = Trial::test(
        "libm_log::replica_is_bitwise_glibc",
        replica_is_bitwise_glibc,
    )
    .with_ignored_flag(reason.is_some());
    libtest_mimic::run(&args, vec![trial]).exit();
}
