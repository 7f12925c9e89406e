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
