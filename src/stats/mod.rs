//! Steady-state statistics of time series: the rheological observables of a sheared run, their
//! means, and honest error bars.
//!
//! ## Observables
//! From the stress tensor σ (row-major `[xx, xy, xz, yx, yy, yz, zx, zy, zz]`, the order of the
//! `nc_xx … nc_zz` columns of `timeseries.csv`), the shear rate γ̇ and the solvent viscosity η₀
//! (the paper's definitions):
//!
//! | quantity | formula | function |
//! |---|---|---|
//! | shear stress | τ = (σxy + σyx)/2 | [`shear_stress`] |
//! | pressure | p = −tr σ / 3 | [`pressure`] |
//! | shear viscosity | η_τ = τ / (η₀ γ̇) | [`rheology`], [`rheology_series`] |
//! | normal viscosity | η_p = p / (η₀ γ̇) | [`rheology`], [`rheology_series`] |
//! | friction coefficient | μ = η_τ / η_p = τ / p | [`rheology`], [`rheology_series`] |
//! | contact number | Z = 2 N_c / N | [`contact_number`] |
//!
//! The contact and lubrication parts are the same functions applied to the partial tensors
//! (e.g. contact = `nc + sc`, lubrication = `nl + sl`, summed with [`add_tensors`] or
//! [`add_tensor_series`]). Which sign σ carries is the recorder's convention; these functions
//! apply the formulas as written.
//!
//! ## Error of a steady-state mean
//! For a stationary series x₀ … x_{N−1} with mean x̄, autocovariance C(t) and normalised
//! autocorrelation ρ(t) = C(t)/C(0), the variance of x̄ is, for N ≫ τ_int,
//!
//! Var(x̄) ≈ C(0) τ_int / N,  τ_int = 1 + 2 Σ_{t≥1} ρ(t),  n_eff = N / τ_int.
//!
//! Two estimators of it, meant to be read side by side ([`compare_estimators`]):
//! - [`autocorrelation_estimate`]: τ_int from [`integrated_time`], the empirical
//!   autocorrelation summed up to Sokal's automatic window with c = 5 — the algorithm of emcee's
//!   `integrated_time` (checked against it on committed series, see `ci/emcee_crosscheck.py`).
//! - [`blocking_estimate`]: Flyvbjerg–Petersen blocking ([`blocking_levels`]), with the plateau
//!   picked by the criterion of Lee et al. ([`optimal_block`]), as pyblock does.
//!
//! Both assume the run has reached steady state over the samples given: cut the transient first
//! (e.g. with [`after_strain`]). Both flag as unreliable a series shorter than
//! [`MIN_AUTOCORRELATION_TIMES`] = 50 autocorrelation times (emcee's criterion): below that, τ_int
//! itself is poorly known and usually underestimated.
//!
//! ## Replicas
//! A single run's error bar can be far too small: for one YADE state point, three runs differing
//! only in the seed of the initial configuration scattered ~20× more than each run's
//! autocorrelation SEM claimed (slow drifts of the microstructure, longer than the window can
//! see). [`replica_spread`] gives the SEM from the scatter of independent runs, and
//! [`combine_replicas`] takes the larger of the within-run and between-replica errors and says
//! which one it took.
//!
//! ## Example
//! ```
//! use rheodem::stats::{after_strain, compare_estimators, rheology_series, Tensor};
//!
//! // A stand-in for the recorded stress: σxy = σyx fluctuating around 2, tr σ around −9.
//! let (shear_rate, eta0, strain_per_sample) = (1e-3, 1.0, 0.05);
//! let mut noise = 0.0;
//! let mut seed: u64 = 1;
//! let mut stress: Vec<Tensor> = Vec::new();
//! let mut strain = Vec::new();
//! for step in 0..20_000 {
//!     seed ^= seed << 13;
//!     seed ^= seed >> 7;
//!     seed ^= seed << 17;
//!     noise = 0.8 * noise + (seed as f64 / u64::MAX as f64 - 0.5);
//!     let s = 2e-3 * (1.0 + 0.1 * noise);
//!     stress.push([-3e-3, s, 0.0, s, -3e-3, 0.0, 0.0, 0.0, -3e-3]);
//!     strain.push(step as f64 * strain_per_sample);
//! }
//! let r = rheology_series(&stress, shear_rate, eta0).unwrap();
//! let steady = after_strain(&r.eta_tau, &strain, 100.0).unwrap(); // drop the transient
//! let check = compare_estimators(steady).unwrap();
//! let a = check.autocorrelation;
//! assert!((a.mean - 2.0).abs() < 5.0 * a.sem);
//! assert!(check.reliable, "{check:?}");
//! println!("η_τ = {:.4} ± {:.4} (τ_int {:.1}, n_eff {:.0})", a.mean, a.sem, a.tau_int, a.n_eff);
//! ```
//!
//! ## Allocation
//! The estimators on `&[f64]` allocate nothing, except [`blocking_levels`] (one copy of the
//! series, halved in place, plus one entry per level) and the `*_series` helpers, which return
//! new vectors.

/// Sokal's window factor: the window M is the first lag with M ≥ c·τ̂_int(M) (emcee's default).
pub const SOKAL_C: f64 = 5.0;

/// A series is flagged unreliable when it is shorter than this many integrated autocorrelation
/// times, N < 50 τ_int (emcee's `tol`).
pub const MIN_AUTOCORRELATION_TIMES: f64 = 50.0;

/// How many standard deviations apart two SEM estimates may be and still count as agreeing in
/// [`compare_estimators`].
pub const AGREEMENT_SIGMAS: f64 = 2.0;

/// A stress tensor, row-major: `[xx, xy, xz, yx, yy, yz, zx, zy, zz]`.
pub type Tensor = [f64; 9];

mod blocking;
mod observables;
mod replicas;

pub use blocking::{
    blocking_estimate, blocking_levels, compare_estimators, optimal_block, BlockLevel,
    EstimatorCheck,
};
pub use observables::{
    add_tensor_series, add_tensors, after_strain, contact_number, contact_number_series, pressure,
    rheology, rheology_series, shear_stress, Rheology, RheologySeries,
};
pub use replicas::{
    combine_means, combine_replicas, replica_spread, t_factor_68, Combined, ErrorSource,
    ReplicaSpread, ONE_SIGMA_COVERAGE,
};

/// Why a statistic could not be computed.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum StatsError {
    /// Fewer samples than the statistic needs.
    #[error("series of {len} samples is too short: at least {min} needed")]
    TooShort {
        /// Samples given.
        len: usize,
        /// Samples needed.
        min: usize,
    },
    /// A NaN or infinite sample (e.g. a run that blew up).
    #[error("sample {index} is not finite ({value})")]
    NonFinite {
        /// Its index in the series.
        index: usize,
        /// Its value.
        value: f64,
    },
    /// Two series that must pair up have different lengths.
    #[error("series lengths differ: {left} and {right}")]
    LengthMismatch {
        /// Length of the first.
        left: usize,
        /// Length of the second.
        right: usize,
    },
    /// η₀·γ̇ is zero or not finite, so no viscosity can be formed.
    #[error(
        "viscous stress scale eta0*shear_rate = {eta0}*{shear_rate} is not finite and non-zero"
    )]
    BadScale {
        /// γ̇ given.
        shear_rate: f64,
        /// η₀ given.
        eta0: f64,
    },
    /// Sokal's window factor must be finite and positive.
    #[error("window factor c = {c} is not finite and positive")]
    BadWindowFactor {
        /// The factor given.
        c: f64,
    },
    /// Combining replicas needs at least two of them.
    #[error("{n} replica(s) given: combining needs at least 2")]
    TooFewReplicas {
        /// Replicas given.
        n: usize,
    },
    /// A contact number needs at least one particle.
    #[error("contact number of a system with no particles")]
    NoParticles,
}

fn check_series(x: &[f64], min: usize) -> Result<(), StatsError> {
    if x.len() < min {
        return Err(StatsError::TooShort { len: x.len(), min });
    }
    match x.iter().position(|v| !v.is_finite()) {
        Some(index) => Err(StatsError::NonFinite {
            index,
            value: x[index],
        }),
        None => Ok(()),
    }
}

fn is_constant(x: &[f64]) -> bool {
    x.iter().all(|&v| v == x[0])
}

/// The arithmetic mean x̄ = (1/N) Σ xᵢ (NaN for an empty slice).
pub fn mean(x: &[f64]) -> f64 {
    x.iter().sum::<f64>() / x.len() as f64
}

/// Σ_{i=0}^{N−1−lag} (xᵢ − m)(x_{i+lag} − m): the unnormalised lagged product sum about `m`.
fn lag_sum(x: &[f64], m: f64, lag: usize) -> f64 {
    x.iter()
        .zip(&x[lag..])
        .map(|(a, b)| (a - m) * (b - m))
        .sum()
}

/// The autocovariance at `lag` about the sample mean, with the 1/N normalisation (the biased,
/// positive-definite estimator that emcee and Sokal use):
///
/// Ĉ(t) = (1/N) Σ_{i=0}^{N−1−t} (xᵢ − x̄)(x_{i+t} − x̄).
///
/// Ĉ(0) is the variance with 1/N. Zero for `lag ≥ N`; NaN for an empty slice.
pub fn autocovariance(x: &[f64], lag: usize) -> f64 {
    if lag >= x.len() {
        return if x.is_empty() { f64::NAN } else { 0.0 };
    }
    lag_sum(x, mean(x), lag) / x.len() as f64
}

/// The normalised autocorrelation ρ̂(t) = Ĉ(t)/Ĉ(0) (see [`autocovariance`]); NaN for a constant
/// series.
pub fn autocorrelation(x: &[f64], lag: usize) -> f64 {
    autocovariance(x, lag) / autocovariance(x, 0)
}

/// Integrated autocorrelation time, with the window that produced it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct IntegratedTime {
    /// τ̂_int = 1 + 2 Σ_{t=1}^{M} ρ̂(t), in samples.
    pub tau: f64,
    /// The window M.
    pub window: usize,
    /// Statistical error of τ̂ (Madras & Sokal 1988): σ_τ ≈ τ̂ √(2(2M+1)/N).
    pub tau_err: f64,
    /// Whether some M < N met M ≥ c·τ̂(M). It always does in exact arithmetic (the sum to
    /// N − 1 of the mean-subtracted autocorrelation makes τ̂(N−1) = 0); when rounding prevents it,
    /// the whole series is the window and the estimate is not to be trusted.
    pub window_found: bool,
}

/// The integrated autocorrelation time by Sokal's automatic windowing, as emcee computes it.
///
/// τ̂_int(M) = 1 + 2 Σ_{t=1}^{M} ρ̂(t), with ρ̂ from [`autocorrelation`], and the window M is the
/// smallest lag with M ≥ c·τ̂_int(M) (Sokal 1997, §3; emcee's `auto_window`). Use
/// c = [`SOKAL_C`] = 5 unless you know better: a larger c lowers the truncation bias
/// (−2 Σ_{t>M} ρ(t)) and raises the noise.
///
/// A constant series has τ_int = 1 and window 0 here (emcee returns NaN). Where no window is found
/// (see [`IntegratedTime::window_found`]) the sum runs over the whole series, where emcee would
/// fall back to τ = 1.
///
/// Cost: N·M multiply-adds, no allocation; the ρ̂(t) are summed directly (emcee uses an FFT,
/// which agrees to rounding). For a series whose τ_int is thousands of samples long, thin it
/// first (keep every k-th sample with k well below τ_int): little is lost.
pub fn integrated_time(x: &[f64], c: f64) -> Result<IntegratedTime, StatsError> {
    check_series(x, 2)?;
    if !(c.is_finite() && c > 0.0) {
        return Err(StatsError::BadWindowFactor { c });
    }
    let n = x.len();
    if is_constant(x) {
        return Ok(IntegratedTime {
            tau: 1.0,
            window: 0,
            tau_err: 0.0,
            window_found: true,
        });
    }
    let m = mean(x);
    let c0 = lag_sum(x, m, 0);
    let mut tau = 1.0;
    let mut window = n - 1;
    let mut window_found = false;
    for lag in 1..n {
        tau += 2.0 * lag_sum(x, m, lag) / c0;
        if lag as f64 >= c * tau {
            window = lag;
            window_found = true;
            break;
        }
    }
    let tau_err = tau.abs() * (2.0 * (2 * window + 1) as f64 / n as f64).sqrt();
    Ok(IntegratedTime {
        tau,
        window,
        tau_err,
        window_found,
    })
}

/// Whether `n` samples span at least `min_taus` autocorrelation times: n ≥ min_taus·τ_int. With
/// `min_taus` = [`MIN_AUTOCORRELATION_TIMES`] this is the negation of emcee's
/// "chain is too short" flag (tol·τ > n).
pub fn long_enough(n: usize, tau_int: f64, min_taus: f64) -> bool {
    n as f64 >= min_taus * tau_int
}

/// Which estimator produced a [`SteadyState`], with what it saw.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Method {
    /// [`autocorrelation_estimate`].
    Autocorrelation {
        /// Sokal's window M.
        window: usize,
        /// Statistical error of τ̂_int ([`IntegratedTime::tau_err`]).
        tau_err: f64,
    },
    /// [`blocking_estimate`].
    Blocking {
        /// The level whose standard error was taken (block size 2^level).
        level: usize,
        /// Samples per block at that level.
        block_size: usize,
        /// Blocks at that level.
        n_blocks: usize,
        /// Statistical error of the standard error at that level ([`BlockLevel::std_err_err`]).
        sem_err: f64,
        /// Whether Lee's criterion found a plateau ([`optimal_block`]); if not, the level with the
        /// largest standard error was taken.
        plateau: bool,
    },
}

/// The steady-state mean of one series and its error.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SteadyState {
    /// x̄ over the whole series.
    pub mean: f64,
    /// Standard error of x̄.
    pub sem: f64,
    /// Integrated autocorrelation time, in samples.
    pub tau_int: f64,
    /// Effective number of independent samples, N / τ_int.
    pub n_eff: f64,
    /// Whether the estimate can be trusted: the series spans at least
    /// [`MIN_AUTOCORRELATION_TIMES`] τ_int and the estimator found its window or plateau.
    pub reliable: bool,
    /// How it was estimated.
    pub method: Method,
}

impl SteadyState {
    /// The statistical uncertainty of [`sem`](Self::sem) itself: for the autocorrelation
    /// estimator sem·σ_τ/(2τ̂) (from sem ∝ √τ̂, neglecting the smaller error of Ĉ(0)); for
    /// blocking, the level's [`BlockLevel::std_err_err`].
    pub fn sem_uncertainty(&self) -> f64 {
        match self.method {
            Method::Autocorrelation { tau_err, .. } => {
                if self.tau_int > 0.0 {
                    self.sem * tau_err / (2.0 * self.tau_int)
                } else {
                    0.0
                }
            }
            Method::Blocking { sem_err, .. } => sem_err,
        }
    }
}

/// The steady-state mean and its standard error from the integrated autocorrelation time:
///
/// sem = √(Ĉ(0) τ̂_int / N),  n_eff = N / τ̂_int,
///
/// with Ĉ(0) the 1/N variance and τ̂_int from [`integrated_time`] with c = [`SOKAL_C`].
/// `reliable` is N ≥ 50 τ̂_int (emcee's criterion), the window was found and τ̂_int > 0 (a
/// non-positive τ̂, possible for short anticorrelated series, gives sem = 0 and is flagged).
/// Needs N ≥ 2 finite samples.
pub fn autocorrelation_estimate(x: &[f64]) -> Result<SteadyState, StatsError> {
    let it = integrated_time(x, SOKAL_C)?;
    let n = x.len();
    let var = autocovariance(x, 0).max(0.0);
    let sem = if is_constant(x) {
        0.0
    } else {
        (var * it.tau.max(0.0) / n as f64).sqrt()
    };
    Ok(SteadyState {
        mean: mean(x),
        sem,
        tau_int: it.tau,
        n_eff: n as f64 / it.tau,
        reliable: it.window_found
            && it.tau > 0.0
            && long_enough(n, it.tau, MIN_AUTOCORRELATION_TIMES),
        method: Method::Autocorrelation {
            window: it.window,
            tau_err: it.tau_err,
        },
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn autocovariance_by_hand() {
        let x = [1.0, 2.0, 3.0, 4.0];
        // x̄ = 2.5, deviations −1.5 −0.5 0.5 1.5.
        assert_eq!(autocovariance(&x, 0), 5.0 / 4.0);
        assert_eq!(autocovariance(&x, 1), (0.75 - 0.25 + 0.75) / 4.0);
        assert_eq!(autocovariance(&x, 3), -2.25 / 4.0);
        assert_eq!(autocovariance(&x, 4), 0.0);
        assert_eq!(autocorrelation(&x, 1), 0.25);
    }

    #[test]
    fn window_is_first_lag_past_c_tau() {
        // Alternating series: ρ(1) = −3/4 for these four points, so τ̂(1) = 1 − 3/2 = −1/2 and
        // 1 ≥ 5·(−1/2): the window closes at once.
        let x = [1.0, -1.0, 1.0, -1.0];
        let it = integrated_time(&x, SOKAL_C).unwrap();
        assert_eq!(it.window, 1);
        assert_eq!(it.tau, -0.5);
        assert!(it.window_found);
    }

    #[test]
    fn constant_series_has_zero_error() {
        let x = [0.1; 100];
        let a = autocorrelation_estimate(&x).unwrap();
        assert_eq!((a.sem, a.tau_int, a.n_eff), (0.0, 1.0, 100.0));
        let b = blocking_estimate(&x).unwrap();
        assert_eq!((b.sem, b.tau_int), (0.0, 1.0));
        assert!(compare_estimators(&x).unwrap().agree);
    }

    #[test]
    fn bad_input_is_refused() {
        assert_eq!(
            integrated_time(&[1.0], SOKAL_C),
            Err(StatsError::TooShort { len: 1, min: 2 })
        );
        assert!(matches!(
            autocorrelation_estimate(&[1.0, f64::NAN, 2.0]),
            Err(StatsError::NonFinite { index: 1, .. })
        ));
        assert!(matches!(
            integrated_time(&[1.0, 2.0], 0.0),
            Err(StatsError::BadWindowFactor { .. })
        ));
        assert!(matches!(
            blocking_levels(&[f64::INFINITY, 1.0]),
            Err(StatsError::NonFinite { index: 0, .. })
        ));
        assert_eq!(
            replica_spread(&[1.0]),
            Err(StatsError::TooFewReplicas { n: 1 })
        );
        assert!(matches!(
            rheology(&[0.0; 9], 0.0, 1.0),
            Err(StatsError::BadScale { .. })
        ));
        assert!(matches!(
            rheology_series(&[[0.0; 9]], 1.0, f64::NAN),
            Err(StatsError::BadScale { .. })
        ));
        assert_eq!(contact_number(3, 0), Err(StatsError::NoParticles));
        assert_eq!(
            after_strain(&[1.0, 2.0], &[0.0], 0.5),
            Err(StatsError::LengthMismatch { left: 2, right: 1 })
        );
    }

    #[test]
    fn blocking_levels_halve_and_drop_the_odd_sample() {
        let x = [1.0, 3.0, 5.0, 7.0, 100.0];
        let levels = blocking_levels(&x).unwrap();
        let shape: Vec<_> = levels
            .iter()
            .map(|l| (l.level, l.block_size, l.n_blocks))
            .collect();
        assert_eq!(shape, vec![(0, 1, 5), (1, 2, 2)]);
        // Level 1 holds (1+3)/2 = 2 and (5+7)/2 = 6: the 100 was dropped.
        assert_eq!(levels[1].mean, 4.0);
        // s² = 8, SE = √(8/2) = 2, its error 2/√2.
        assert_eq!(levels[1].std_err, 2.0);
        assert_eq!(levels[1].std_err_err, 2.0 / 2f64.sqrt());
    }

    #[test]
    fn rheology_of_one_sample() {
        // σ with σxy = 2, σyx = 4, tr σ = −9.
        let s = [-1.0, 2.0, 0.5, 4.0, -3.0, 0.0, 0.5, 0.0, -5.0];
        let r = rheology(&s, 0.5, 2.0).unwrap();
        assert_eq!((r.tau, r.p), (3.0, 3.0));
        assert_eq!((r.eta_tau, r.eta_p, r.mu), (3.0, 3.0, 1.0));
        let series = rheology_series(&[s, add_tensors(&s, &s)], 0.5, 2.0).unwrap();
        assert_eq!(series.tau, vec![3.0, 6.0]);
        assert_eq!(series.eta_p, vec![3.0, 6.0]);
        assert_eq!(series.mu, vec![1.0, 1.0]);
    }

    #[test]
    fn contact_number_and_strain_window() {
        assert_eq!(contact_number(3000, 1000), Ok(6.0));
        assert_eq!(contact_number_series(&[0, 5], 10), Ok(vec![0.0, 1.0]));
        let x = [10.0, 11.0, 12.0, 13.0];
        let strain = [0.0, 1.0, 2.0, 3.0];
        assert_eq!(after_strain(&x, &strain, 1.5), Ok(&x[2..]));
        assert_eq!(after_strain(&x, &strain, 1.0), Ok(&x[1..]));
        assert_eq!(after_strain(&x, &strain, 9.0), Ok(&x[4..]));
    }
}
