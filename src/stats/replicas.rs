//! Error bars from independent replicas: the scatter of their means, and the larger of the
//! within-run and between-replica errors.

use super::*;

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
    let means: Vec<f64> = runs.iter().map(|s| s.mean).collect();
    let sems: Vec<f64> = runs.iter().map(|s| s.sem).collect();
    let reliable = runs.iter().all(|s| s.reliable);
    combine_means(&means, &sems, reliable)
}

/// [`combine_replicas`] from the replicas' means and their own SEMs; `reliable` is passed
/// through. Needs R ≥ 2 and as many SEMs as means.
pub fn combine_means(means: &[f64], sems: &[f64], reliable: bool) -> Result<Combined, StatsError> {
    if means.len() < 2 {
        return Err(StatsError::TooFewReplicas { n: means.len() });
    }
    assert_eq!(means.len(), sems.len(), "one SEM per replica mean");
    let r = means.len();
    let spread = replica_spread(means)?;
    let within_sem = sems.iter().map(|s| s * s).sum::<f64>().sqrt() / r as f64;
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
        reliable,
    })
}

/// The probability that a normal variable lies within one standard deviation of its mean,
/// erf(1/√2) = 0.6827: the coverage a "1σ" error bar promises.
pub const ONE_SIGMA_COVERAGE: f64 = 0.682_689_492_137_085_9;

/// The factor that turns the standard error of a mean of R normal replicas, estimated from
/// their own scatter, into the half-width of a 68.27 % confidence interval: the Student t
/// quantile t_{R−1}((1 + 0.6827)/2). It is 1.84 for R = 2, 1.32 for R = 3, 1.14 for R = 5 and
/// tends to 1: with few replicas ± one standard error covers the true mean less often than a
/// 1σ bar promises (58 % for R = 3), because the scatter of three numbers is itself uncertain.
/// Needs R ≥ 2.
pub fn t_factor_68(r: usize) -> f64 {
    use statrs::distribution::{ContinuousCDF, StudentsT};
    assert!(r >= 2, "a t interval needs R >= 2 replicas, got {r}");
    let t = StudentsT::new(0.0, 1.0, (r - 1) as f64).expect("dof > 0");
    let target = 0.5 * (1.0 + ONE_SIGMA_COVERAGE);
    // statrs' own inverse_cdf stops at ~1e-3 relative for large dof: bisect its CDF instead.
    let (mut lo, mut hi) = (0.5, 2.0);
    while hi - lo > 1e-13 {
        let mid = 0.5 * (lo + hi);
        if t.cdf(mid) < target {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    0.5 * (lo + hi)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn t_factors_are_student_quantiles() {
        // Closed forms of the t quantile at p = (1 + 0.6827)/2: tan(π(p − ½)) for one degree
        // of freedom, (2p − 1)/√(2p(1 − p)) for two; the normal's 1 for many.
        let p = 0.5 * (1.0 + ONE_SIGMA_COVERAGE);
        let one = (std::f64::consts::PI * (p - 0.5)).tan();
        let two = (2.0 * p - 1.0) / (2.0 * p * (1.0 - p)).sqrt();
        assert!(
            (t_factor_68(2) - one).abs() < 1e-9,
            "{} vs {one}",
            t_factor_68(2)
        );
        assert!(
            (t_factor_68(3) - two).abs() < 1e-9,
            "{} vs {two}",
            t_factor_68(3)
        );
        assert!(
            (t_factor_68(1000) - 1.0).abs() < 1e-3,
            "{}",
            t_factor_68(1000)
        );
        assert!(t_factor_68(5) > t_factor_68(6));
    }

    #[test]
    fn combined_takes_the_larger_error() {
        let c = combine_means(&[1.0, 2.0, 3.0], &[0.01, 0.01, 0.01], true).unwrap();
        assert_eq!(c.mean, 2.0);
        assert!((c.between_sem - 1.0 / 3f64.sqrt()).abs() < 1e-15);
        assert_eq!(c.source, ErrorSource::BetweenReplicas);
        let c = combine_means(&[1.0, 1.0], &[3.0, 4.0], false).unwrap();
        assert_eq!(
            (c.sem, c.source, c.reliable),
            (2.5, ErrorSource::WithinRun, false)
        );
    }
}
