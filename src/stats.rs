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

/// One level of a Flyvbjerg–Petersen blocking analysis.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BlockLevel {
    /// Level k: the series has been halved k times.
    pub level: usize,
    /// Samples per block, 2^k.
    pub block_size: usize,
    /// Blocks n_k at this level.
    pub n_blocks: usize,
    /// Mean of the block means (of the first n_k·2^k samples).
    pub mean: f64,
    /// The naive standard error of the block means, SE_k = √(s_k² / n_k), with s_k² their
    /// variance with n_k − 1.
    pub std_err: f64,
    /// Its statistical error for Gaussian data, SE_k / √(2(n_k − 1)).
    pub std_err_err: f64,
}

/// Flyvbjerg–Petersen blocking (J. Chem. Phys. 91, 461 (1989)), level by level.
///
/// Level 0 is the series itself; level k+1 averages neighbouring pairs of level k,
/// x'ᵢ = (x_{2i} + x_{2i+1})/2, dropping the last value when n_k is odd. This is repeated while
/// at least two values remain. The standard error SE_k of each level grows with k and levels
/// off at the true standard error of the mean once the blocks are longer than the correlation:
/// that plateau is the estimate. The same levels as pyblock's `reblock` (ddof = 1).
///
/// Allocates one copy of the series and the returned levels. Needs N ≥ 2 finite samples.
pub fn blocking_levels(x: &[f64]) -> Result<Vec<BlockLevel>, StatsError> {
    check_series(x, 2)?;
    let mut data = x.to_vec();
    let mut levels = Vec::new();
    let mut level = 0;
    while data.len() >= 2 {
        let n = data.len();
        let m = mean(&data);
        let s2 = data.iter().map(|v| (v - m) * (v - m)).sum::<f64>() / (n - 1) as f64;
        let std_err = (s2 / n as f64).sqrt();
        levels.push(BlockLevel {
            level,
            block_size: 1 << level,
            n_blocks: n,
            mean: m,
            std_err,
            std_err_err: std_err / (2.0 * (n - 1) as f64).sqrt(),
        });
        let half = n / 2;
        for i in 0..half {
            data[i] = 0.5 * (data[2 * i] + data[2 * i + 1]);
        }
        data.truncate(half);
        level += 1;
    }
    Ok(levels)
}

/// The index into `levels` of the blocking plateau by the criterion of Lee et al.
/// (Phys. Rev. E 83, 066706 (2011), Eq. 14; Wolff 2004, Eq. 47): the smallest level whose block
/// size B = 2^k satisfies
///
/// B³ > 2 N (SE_k / SE_0)⁴,
///
/// where N is the length of the original series (`levels[0].n_blocks`) and (SE_k/SE_0)² estimates
/// τ_int. This is pyblock's `find_optimal_block`. `None` when no level qualifies: the series is
/// too short for blocking to reach a plateau.
pub fn optimal_block(levels: &[BlockLevel]) -> Option<usize> {
    let first = levels.first()?;
    let n = first.n_blocks as f64;
    levels.iter().position(|l| {
        let ratio = l.std_err / first.std_err;
        (l.block_size as f64).powi(3) > 2.0 * n * ratio.powi(4)
    })
}

/// The steady-state mean and its standard error by blocking: sem = SE at the plateau level
/// ([`optimal_block`]), τ_int = (SE_plateau / SE_0)², n_eff = N / τ_int; the mean is that of the
/// whole series.
///
/// Without a plateau, the level with the largest SE is taken (the conservative choice) and the
/// result is unreliable. `reliable` also needs N ≥ 50 τ_int, as for
/// [`autocorrelation_estimate`]. Needs N ≥ 2 finite samples.
pub fn blocking_estimate(x: &[f64]) -> Result<SteadyState, StatsError> {
    let levels = blocking_levels(x)?;
    let n = x.len();
    let m = mean(x);
    if is_constant(x) {
        return Ok(SteadyState {
            mean: m,
            sem: 0.0,
            tau_int: 1.0,
            n_eff: n as f64,
            reliable: true,
            method: Method::Blocking {
                level: 0,
                block_size: 1,
                n_blocks: n,
                sem_err: 0.0,
                plateau: true,
            },
        });
    }
    let (index, plateau) = match optimal_block(&levels) {
        Some(i) => (i, true),
        None => {
            let i = levels
                .iter()
                .enumerate()
                .max_by(|a, b| a.1.std_err.total_cmp(&b.1.std_err))
                .map(|(i, _)| i)
                .unwrap_or(0);
            (i, false)
        }
    };
    let l = levels[index];
    let tau = (l.std_err / levels[0].std_err).powi(2);
    Ok(SteadyState {
        mean: m,
        sem: l.std_err,
        tau_int: tau,
        n_eff: n as f64 / tau,
        reliable: plateau && long_enough(n, tau, MIN_AUTOCORRELATION_TIMES),
        method: Method::Blocking {
            level: l.level,
            block_size: l.block_size,
            n_blocks: l.n_blocks,
            sem_err: l.std_err_err,
            plateau,
        },
    })
}

/// Both estimators on one series, side by side.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct EstimatorCheck {
    /// [`autocorrelation_estimate`].
    pub autocorrelation: SteadyState,
    /// [`blocking_estimate`].
    pub blocking: SteadyState,
    /// sem(blocking) / sem(autocorrelation).
    pub sem_ratio: f64,
    /// Whether the two SEMs agree within [`AGREEMENT_SIGMAS`] of their combined uncertainty:
    /// |sem_a − sem_b| ≤ 2 √(u_a² + u_b²), with u from [`SteadyState::sem_uncertainty`]. (The two
    /// come from the same data, so their difference scatters less than this: the test is
    /// lenient, and a disagreement is a real warning.)
    pub agree: bool,
    /// Both estimates reliable and in agreement. Stricter than either flag alone: a short,
    /// strongly correlated series can underestimate τ̂_int so much that it passes emcee's
    /// N ≥ 50 τ̂ test, while blocking, which sees the larger τ, does not.
    pub reliable: bool,
}

/// Runs [`autocorrelation_estimate`] and [`blocking_estimate`] on `x` and says whether their
/// SEMs agree. When they do not, or either is unreliable, the series is too short or not
/// stationary ([`EstimatorCheck::reliable`] says so in one flag).
pub fn compare_estimators(x: &[f64]) -> Result<EstimatorCheck, StatsError> {
    let a = autocorrelation_estimate(x)?;
    let b = blocking_estimate(x)?;
    let tolerance = AGREEMENT_SIGMAS * a.sem_uncertainty().hypot(b.sem_uncertainty());
    let agree = (a.sem - b.sem).abs() <= tolerance;
    Ok(EstimatorCheck {
        autocorrelation: a,
        blocking: b,
        sem_ratio: b.sem / a.sem,
        agree,
        reliable: agree && a.reliable && b.reliable,
    })
}

/// The scatter of the means of independent replicas (runs of one state point that differ only
/// in their random seed).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ReplicaSpread {
    /// Number of replicas R.
    pub n: usize,
    /// Their average, m̄ = (1/R) Σ mᵣ.
    pub mean: f64,
    /// Their standard deviation, s = √(Σ (mᵣ − m̄)² / (R − 1)).
    pub sd: f64,
    /// The SEM of m̄ from the scatter, s / √R. With few replicas it is itself uncertain, by a
    /// factor ~1/√(2(R − 1)) (50 % for R = 3).
    pub sem: f64,
}

/// The mean over independent replicas and its SEM from their scatter (see [`ReplicaSpread`]).
/// Needs R ≥ 2 finite means.
pub fn replica_spread(means: &[f64]) -> Result<ReplicaSpread, StatsError> {
    if means.len() < 2 {
        return Err(StatsError::TooFewReplicas { n: means.len() });
    }
    check_series(means, 2)?;
    let r = means.len();
    let m = mean(means);
    let sd = (means.iter().map(|v| (v - m) * (v - m)).sum::<f64>() / (r - 1) as f64).sqrt();
    Ok(ReplicaSpread {
        n: r,
        mean: m,
        sd,
        sem: sd / (r as f64).sqrt(),
    })
}

/// Which error a [`Combined`] estimate reports.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ErrorSource {
    /// The runs' own SEMs, propagated (they were at least as large as the replica scatter).
    WithinRun,
    /// The scatter between replicas (larger than the runs' own SEMs claimed).
    BetweenReplicas,
}

/// The combined estimate of independent replicas of one state point.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Combined {
    /// Number of replicas R.
    pub n_replicas: usize,
    /// The unweighted average of the replica means.
    pub mean: f64,
    /// The reported SEM: max(within_sem, between_sem).
    pub sem: f64,
    /// The runs' own SEMs propagated to the average: √(Σ semᵣ²) / R.
    pub within_sem: f64,
    /// The SEM from the scatter of the replica means ([`ReplicaSpread::sem`]).
    pub between_sem: f64,
    /// between_sem / within_sem: near 1 when the runs' error bars are honest, ≫ 1 when they
    /// miss slow fluctuations.
    pub ratio: f64,
    /// Which of the two `sem` is.
    pub source: ErrorSource,
    /// Whether every replica's own estimate was reliable.
    pub reliable: bool,
}

/// Combines independent replicas: their unweighted mean, with the larger of the within-run error
/// √(Σ semᵣ²)/R and the between-replica error s/√R, and which one that was.
///
/// Unweighted, because replicas of one point have the same length and statistics by design, and
/// because a weighting by the runs' own SEMs would trust exactly the numbers being checked.
/// Needs R ≥ 2.
pub fn combine_replicas(runs: &[SteadyState]) -> Result<Combined, StatsError> {
    if runs.len() < 2 {
        return Err(StatsError::TooFewReplicas { n: runs.len() });
    }
    let r = runs.len();
    let mut means = Vec::with_capacity(r);
    means.extend(runs.iter().map(|s| s.mean));
    let spread = replica_spread(&means)?;
    let within_sem = runs.iter().map(|s| s.sem * s.sem).sum::<f64>().sqrt() / r as f64;
    let between_sem = spread.sem;
    let source = if between_sem > within_sem {
        ErrorSource::BetweenReplicas
    } else {
        ErrorSource::WithinRun
    };
    Ok(Combined {
        n_replicas: r,
        mean: spread.mean,
        sem: within_sem.max(between_sem),
        within_sem,
        between_sem,
        ratio: between_sem / within_sem,
        source,
        reliable: runs.iter().all(|s| s.reliable),
    })
}

/// The shear stress τ = (σxy + σyx)/2.
pub fn shear_stress(s: &Tensor) -> f64 {
    0.5 * (s[1] + s[3])
}

/// The pressure p = −(σxx + σyy + σzz)/3.
pub fn pressure(s: &Tensor) -> f64 {
    -(s[0] + s[4] + s[8]) / 3.0
}

/// The component-wise sum of two tensors (e.g. normal + shear contact stress).
pub fn add_tensors(a: &Tensor, b: &Tensor) -> Tensor {
    std::array::from_fn(|i| a[i] + b[i])
}

/// The sample-by-sample sum of two tensor series of equal length.
pub fn add_tensor_series(a: &[Tensor], b: &[Tensor]) -> Result<Vec<Tensor>, StatsError> {
    if a.len() != b.len() {
        return Err(StatsError::LengthMismatch {
            left: a.len(),
            right: b.len(),
        });
    }
    Ok(a.iter().zip(b).map(|(x, y)| add_tensors(x, y)).collect())
}

/// The rheological observables of one stress sample.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Rheology {
    /// τ = (σxy + σyx)/2.
    pub tau: f64,
    /// p = −tr σ / 3.
    pub p: f64,
    /// η_τ = τ / (η₀ γ̇).
    pub eta_tau: f64,
    /// η_p = p / (η₀ γ̇).
    pub eta_p: f64,
    /// μ = η_τ / η_p = τ / p (infinite or NaN where p = 0).
    pub mu: f64,
}

fn viscous_scale(shear_rate: f64, eta0: f64) -> Result<f64, StatsError> {
    let scale = eta0 * shear_rate;
    if scale.is_finite() && scale != 0.0 {
        Ok(scale)
    } else {
        Err(StatsError::BadScale { shear_rate, eta0 })
    }
}

fn rheology_scaled(s: &Tensor, scale: f64) -> Rheology {
    let tau = shear_stress(s);
    let p = pressure(s);
    Rheology {
        tau,
        p,
        eta_tau: tau / scale,
        eta_p: p / scale,
        mu: tau / p,
    }
}

/// τ, p, η_τ, η_p and μ of one stress sample at shear rate γ̇ with solvent viscosity η₀. Fails
/// when η₀γ̇ is zero or not finite.
pub fn rheology(s: &Tensor, shear_rate: f64, eta0: f64) -> Result<Rheology, StatsError> {
    Ok(rheology_scaled(s, viscous_scale(shear_rate, eta0)?))
}

/// Time series of the rheological observables, one entry per stress sample.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct RheologySeries {
    /// τ = (σxy + σyx)/2.
    pub tau: Vec<f64>,
    /// p = −tr σ / 3.
    pub p: Vec<f64>,
    /// η_τ = τ / (η₀ γ̇).
    pub eta_tau: Vec<f64>,
    /// η_p = p / (η₀ γ̇).
    pub eta_p: Vec<f64>,
    /// μ = τ / p.
    pub mu: Vec<f64>,
}

/// [`rheology`] for every sample of a stress series (steady shear: one γ̇ and η₀ for all).
pub fn rheology_series(
    stress: &[Tensor],
    shear_rate: f64,
    eta0: f64,
) -> Result<RheologySeries, StatsError> {
    let scale = viscous_scale(shear_rate, eta0)?;
    let n = stress.len();
    let mut out = RheologySeries {
        tau: Vec::with_capacity(n),
        p: Vec::with_capacity(n),
        eta_tau: Vec::with_capacity(n),
        eta_p: Vec::with_capacity(n),
        mu: Vec::with_capacity(n),
    };
    for s in stress {
        let r = rheology_scaled(s, scale);
        out.tau.push(r.tau);
        out.p.push(r.p);
        out.eta_tau.push(r.eta_tau);
        out.eta_p.push(r.eta_p);
        out.mu.push(r.mu);
    }
    Ok(out)
}

/// The contact number Z = 2 N_c / N: contacts per particle, each contact shared by two.
pub fn contact_number(contacts: usize, particles: usize) -> Result<f64, StatsError> {
    if particles == 0 {
        return Err(StatsError::NoParticles);
    }
    Ok(2.0 * contacts as f64 / particles as f64)
}

/// [`contact_number`] for every sample of a contact-count series.
pub fn contact_number_series(contacts: &[usize], particles: usize) -> Result<Vec<f64>, StatsError> {
    contacts
        .iter()
        .map(|&c| contact_number(c, particles))
        .collect()
}

/// The tail of `x` from the first sample whose accumulated strain is at least `start` (e.g. the
/// steady part after the transient: the paper averages over the last 7.5 strains). `strain` runs
/// alongside `x` and must not decrease; empty when no sample reaches `start`.
pub fn after_strain<'a>(x: &'a [f64], strain: &[f64], start: f64) -> Result<&'a [f64], StatsError> {
    if x.len() != strain.len() {
        return Err(StatsError::LengthMismatch {
            left: x.len(),
            right: strain.len(),
        });
    }
    let first = strain.partition_point(|&s| s < start);
    Ok(&x[first..])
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
