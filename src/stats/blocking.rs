//! Flyvbjerg–Petersen blocking, with the plateau picked by the criterion of Lee et al. (as
//! pyblock does), and the side-by-side check of the two estimators of a mean's error.

use super::*;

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
