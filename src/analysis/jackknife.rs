//! Delete-one-block jackknife (Efron & Tibshirani 1993, ch. 11) for the error bars of fitted and
//! derived quantities, as the paper uses for its critical-scaling parameters (Sec. V).
//!
//! With K blocks and the estimate θ₍ₖ₎ from the data without block k, the jackknife variance is
//! σ² = (K − 1)/K Σₖ (θ₍ₖ₎ − θ̄)². Blocks are formed from point indices i ↦ i mod K, so K equal
//! to the number of points is the plain leave-one-out jackknife.

/// The indices kept when block `k` of `blocks` is left out of `n` points.
pub fn kept(n: usize, blocks: usize, k: usize) -> Vec<usize> {
    (0..n).filter(|i| i % blocks != k).collect()
}

/// Jackknife standard errors of each component from the delete-one-block estimates
/// `estimates[k][q]` (q-th quantity without block k). Needs at least 2 blocks.
pub fn errors(estimates: &[Vec<f64>]) -> Vec<f64> {
    let kb = estimates.len();
    if kb < 2 {
        return vec![f64::NAN; estimates.first().map_or(0, Vec::len)];
    }
    let nq = estimates[0].len();
    (0..nq)
        .map(|q| {
            let mean = estimates.iter().map(|e| e[q]).sum::<f64>() / kb as f64;
            let ss: f64 = estimates.iter().map(|e| (e[q] - mean).powi(2)).sum();
            ((kb as f64 - 1.0) / kb as f64 * ss).sqrt()
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn jackknife_of_the_mean_is_the_standard_error() {
        // For the sample mean the leave-one-out jackknife equals s/√n exactly.
        let x = [1.0, 4.0, 2.0, 8.0, 5.0, 7.0];
        let n = x.len();
        let est: Vec<Vec<f64>> = (0..n)
            .map(|k| {
                let keep = kept(n, n, k);
                vec![keep.iter().map(|&i| x[i]).sum::<f64>() / keep.len() as f64]
            })
            .collect();
        let mean = x.iter().sum::<f64>() / n as f64;
        let s2 = x.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / (n as f64 - 1.0);
        let se = (s2 / n as f64).sqrt();
        assert!((errors(&est)[0] - se).abs() < 1e-12);
    }

    #[test]
    fn blocks_partition_the_points() {
        let n = 10;
        let mut seen = vec![0; n];
        for k in 0..3 {
            let keep = kept(n, 3, k);
            for i in 0..n {
                if !keep.contains(&i) {
                    seen[i] += 1;
                }
            }
        }
        assert!(seen.iter().all(|&c| c == 1));
    }
}
