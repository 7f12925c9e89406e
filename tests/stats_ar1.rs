//! The steady-state estimators on series with known answers: seeded AR(1) processes
//! x_{t+1} = φ x_t + ε_t (ε standard normal, x₀ drawn from the stationary law), whose
//! integrated autocorrelation time is τ_int = (1 + φ)/(1 − φ) (19 for φ = 0.9) and whose
//! variance of the mean over N samples is exactly
//!
//! Var(x̄) = σ²/N · [1 + 2 Σ_{t=1}^{N−1} (1 − t/N) φ^t],  σ² = 1/(1 − φ²).
//!
//! Tolerances are the estimators' own statistical errors (Madras–Sokal for τ̂, √(2(n−1)) for a
//! blocking level), with 3σ margins; every test uses fixed seeds, so it is deterministic.

use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rheodem::stats::{
    autocorrelation_estimate, blocking_estimate, blocking_levels, combine_replicas,
    compare_estimators, integrated_time, optimal_block, replica_spread, ErrorSource, Method,
    SteadyState, SOKAL_C,
};

const PHI: f64 = 0.9;

fn tau_exact(phi: f64) -> f64 {
    (1.0 + phi) / (1.0 - phi)
}

/// A standard normal deviate by Box–Muller (one of the pair; plenty for tests).
fn normal(rng: &mut ChaCha8Rng) -> f64 {
    let u1: f64 = 1.0 - rng.random::<f64>(); // (0, 1]
    let u2: f64 = rng.random();
    (-2.0 * u1.ln()).sqrt() * (std::f64::consts::TAU * u2).cos()
}

fn ar1(phi: f64, n: usize, seed: u64) -> Vec<f64> {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let mut x = normal(&mut rng) / (1.0 - phi * phi).sqrt();
    let mut out = Vec::with_capacity(n);
    for _ in 0..n {
        out.push(x);
        x = phi * x + normal(&mut rng);
    }
    out
}

/// √Var(x̄) of N samples of the stationary AR(1), summed exactly.
fn sem_exact(phi: f64, n: usize) -> f64 {
    let nf = n as f64;
    let mut sum = 1.0;
    let mut pt = 1.0;
    for t in 1..n {
        pt *= phi;
        if pt < 1e-300 {
            break;
        }
        sum += 2.0 * (1.0 - t as f64 / nf) * pt;
    }
    (sum / (1.0 - phi * phi) / nf).sqrt()
}

fn window_of(s: &SteadyState) -> usize {
    match s.method {
        Method::Autocorrelation { window, .. } => window,
        Method::Blocking { .. } => panic!("not an autocorrelation estimate"),
    }
}

#[test]
fn ar1_tau_int_is_19_at_several_lengths() {
    let tau = tau_exact(PHI);
    for (i, &n) in [10_000usize, 100_000, 1_000_000, 4_000_000]
        .iter()
        .enumerate()
    {
        let x = ar1(PHI, n, 100 + i as u64);
        let it = integrated_time(&x, SOKAL_C).unwrap();
        // Systematic part: mean subtraction lowers every ρ̂(t) by ~τ/N, i.e. τ̂ by ~(2M+1)τ/N.
        let bias = (2 * it.window + 1) as f64 * tau / n as f64;
        let rel = it.tau / tau - 1.0;
        eprintln!(
            "N = {n:>8}: tau = {:.3} (exact {tau}), rel {:+.4}, window {}, sigma_tau {:.3}",
            it.tau, rel, it.window, it.tau_err
        );
        assert!(it.window_found);
        assert!(
            (it.tau - tau).abs() <= 3.0 * it.tau_err + bias,
            "N = {n}: tau = {} vs {tau} ± 3·{}",
            it.tau,
            it.tau_err
        );
        if n >= 1_000_000 {
            assert!(rel.abs() < 0.04, "N = {n}: tau off by {rel:+.4}");
        }
        // Sokal's window lands near c·τ.
        assert!((it.window as f64 - SOKAL_C * tau).abs() < 0.3 * SOKAL_C * tau);
    }
}

#[test]
fn ar1_sem_matches_the_exact_variance_of_the_mean() {
    let n = 1_000_000;
    let x = ar1(PHI, n, 7);
    let s = autocorrelation_estimate(&x).unwrap();
    let exact = sem_exact(PHI, n);
    let tau = tau_exact(PHI);
    let Method::Autocorrelation { tau_err, .. } = s.method else {
        panic!("autocorrelation method expected")
    };
    // sem ∝ √(Ĉ(0) τ̂): relative error ½ √((σ_τ/τ)² + 2 τ_{x²}/N), with τ_{x²} = (1+φ²)/(1−φ²)
    // the autocorrelation time of x² for a Gaussian AR(1).
    let tau_sq = (1.0 + PHI * PHI) / (1.0 - PHI * PHI);
    let rel_err = 0.5 * ((tau_err / tau).powi(2) + 2.0 * tau_sq / n as f64).sqrt();
    eprintln!(
        "sem = {:.6e}, exact {exact:.6e}, ratio {:.4}, expected rel err {rel_err:.4}",
        s.sem,
        s.sem / exact
    );
    assert!((s.sem / exact - 1.0).abs() <= 3.0 * rel_err);
    assert!(s.reliable);
    assert!((s.n_eff - n as f64 / tau).abs() <= 0.05 * n as f64 / tau);
    assert!(s.mean.abs() <= 4.0 * exact, "the mean is 0 within 4 SEM");
}

#[test]
fn white_noise_has_tau_one() {
    let n = 100_000;
    let x = ar1(0.0, n, 11);
    let it = integrated_time(&x, SOKAL_C).unwrap();
    eprintln!(
        "white noise: tau = {:.4} ± {:.4}, window {}",
        it.tau, it.tau_err, it.window
    );
    assert!((it.tau - 1.0).abs() <= 3.0 * it.tau_err);
    assert!(it.window <= 10, "window {} for white noise", it.window);
    let b = blocking_estimate(&x).unwrap();
    let Method::Blocking { sem_err, .. } = b.method else {
        panic!("blocking method expected")
    };
    // τ_blocking = (SE_k/SE_0)²: relative error about 2·sem_err/sem.
    eprintln!("white noise: blocking tau = {:.4}", b.tau_int);
    assert!((b.tau_int - 1.0).abs() <= 3.0 * 2.0 * sem_err / b.sem);
    let exact = 1.0 / (n as f64).sqrt();
    assert!((b.sem / exact - 1.0).abs() <= 3.0 * sem_err / b.sem);
}

#[test]
fn blocking_plateau_matches_exact_sem_and_autocorrelation() {
    let n = 1_000_000;
    let x = ar1(PHI, n, 13);
    let exact = sem_exact(PHI, n);
    let tau = tau_exact(PHI);
    let b = blocking_estimate(&x).unwrap();
    let Method::Blocking {
        block_size,
        n_blocks,
        sem_err,
        plateau,
        ..
    } = b.method
    else {
        panic!("blocking method expected")
    };
    eprintln!(
        "blocking: sem = {:.6e} ± {sem_err:.2e}, exact {exact:.6e}, tau {:.3}, B = {block_size}, {n_blocks} blocks",
        b.sem, b.tau_int
    );
    assert!(plateau && b.reliable);
    assert!((b.sem - exact).abs() <= 3.0 * sem_err);
    // Lee's criterion B³ > 2N τ² puts the plateau near (2Nτ²)^{1/3} ≈ 900 samples: within a
    // factor 2 (one level) of it.
    let b_opt = (2.0 * n as f64 * tau * tau).cbrt();
    assert!(block_size as f64 >= b_opt / 2.0 && block_size as f64 <= 2.0 * b_opt);
    // The levels below the plateau underestimate; those above agree with it within error.
    let levels = blocking_levels(&x).unwrap();
    let k = optimal_block(&levels).unwrap();
    assert!(levels[0].std_err < 0.3 * exact);
    for l in &levels[k..k + 3] {
        assert!((l.std_err - exact).abs() <= 3.0 * l.std_err_err);
    }
    let check = compare_estimators(&x).unwrap();
    eprintln!(
        "blocking/autocorrelation sem ratio {:.4}, agree {}",
        check.sem_ratio, check.agree
    );
    assert!(check.agree);
    assert!((check.sem_ratio - 1.0).abs() < 0.1);
}

#[test]
fn sem_covers_the_true_mean_68_percent_of_the_time() {
    let (replicas, n) = (200, 20_000);
    let tau = tau_exact(PHI);
    let (mut cover1, mut cover2, mut cover1_blocking, mut cover1_naive) = (0, 0, 0, 0);
    let mut taus = Vec::with_capacity(replicas);
    let mut tau_errs = 0.0;
    for seed in 0..replicas as u64 {
        let x = ar1(PHI, n, 1000 + seed);
        let a = autocorrelation_estimate(&x).unwrap();
        let b = blocking_estimate(&x).unwrap();
        assert!(a.reliable, "seed {seed}: N = {n} is > 50 τ");
        let dev = a.mean.abs(); // the true mean is 0
        cover1 += usize::from(dev <= a.sem);
        cover2 += usize::from(dev <= 2.0 * a.sem);
        cover1_blocking += usize::from(dev <= b.sem);
        cover1_naive += usize::from(dev <= a.sem / a.tau_int.sqrt());
        taus.push(a.tau_int);
        let Method::Autocorrelation { tau_err, .. } = a.method else {
            panic!("autocorrelation method expected")
        };
        tau_errs += tau_err;
    }
    let frac = |k: usize| k as f64 / replicas as f64;
    let tau_mean = taus.iter().sum::<f64>() / replicas as f64;
    let tau_sd =
        (taus.iter().map(|t| (t - tau_mean).powi(2)).sum::<f64>() / (replicas - 1) as f64).sqrt();
    let tau_err_mean = tau_errs / replicas as f64;
    eprintln!(
        "coverage 1σ {:.3}, 2σ {:.3}, blocking 1σ {:.3}, naive (τ = 1) 1σ {:.3}",
        frac(cover1),
        frac(cover2),
        frac(cover1_blocking),
        frac(cover1_naive)
    );
    eprintln!(
        "tau over {replicas} series: mean {tau_mean:.3} (exact {tau}), sd {tau_sd:.3}, mean Madras–Sokal sigma {tau_err_mean:.3}"
    );
    // Binomial standard deviation over 200 series: 3.3 % at 68 %, 1.5 % at 95 %; 3σ bands.
    assert!((frac(cover1) - 0.683).abs() <= 0.10);
    assert!((frac(cover2) - 0.954).abs() <= 0.045);
    assert!((frac(cover1_blocking) - 0.683).abs() <= 0.10);
    // Ignoring the correlation (τ = 1) covers far too little: the test can tell.
    assert!(frac(cover1_naive) < 0.35);
    // τ̂ is unbiased to ~1 % here, and its scatter is what Madras–Sokal predicts.
    assert!((tau_mean / tau - 1.0).abs() < 0.03);
    assert!((tau_sd / tau_err_mean - 1.0).abs() < 0.25);
}

#[test]
fn too_short_a_series_is_flagged() {
    // φ = 0.99: τ = 199, so 5000 samples are 25 τ < 50 τ. The windowed τ̂ comes out far too
    // small on this series (77), small enough to pass emcee's N ≥ 50 τ̂ on its own; blocking sees
    // τ ≈ 171 and flags it, and so does the joint check.
    let x = ar1(0.99, 5_000, 17);
    let check = compare_estimators(&x).unwrap();
    let (a, b) = (check.autocorrelation, check.blocking);
    eprintln!(
        "phi 0.99, N 5000: tau {:.1} (exact 199, reliable {}), blocking tau {:.1} (reliable {}), agree {}",
        a.tau_int, a.reliable, b.tau_int, b.reliable, check.agree
    );
    assert!(
        a.tau_int < 0.5 * 199.0,
        "the underestimate this test is about"
    );
    assert!(!b.reliable);
    assert!(!check.reliable);
    // φ = 0.9: 500 samples are 26 τ: flagged; 100 000 are 5000 τ: trusted.
    assert!(
        !autocorrelation_estimate(&ar1(PHI, 500, 19))
            .unwrap()
            .reliable
    );
    let long = ar1(PHI, 100_000, 23);
    assert!(autocorrelation_estimate(&long).unwrap().reliable);
    assert!(blocking_estimate(&long).unwrap().reliable);
    assert!(compare_estimators(&long).unwrap().reliable);
    assert!(window_of(&autocorrelation_estimate(&long).unwrap()) > 50);
}

#[test]
fn honest_replicas_agree_with_their_own_error_bars() {
    let n = 20_000;
    let runs: Vec<SteadyState> = (0..20)
        .map(|seed| autocorrelation_estimate(&ar1(PHI, n, 5000 + seed)).unwrap())
        .collect();
    let c = combine_replicas(&runs).unwrap();
    eprintln!(
        "20 honest replicas: within {:.4e}, between {:.4e}, ratio {:.3}",
        c.within_sem, c.between_sem, c.ratio
    );
    // The between-replica SEM from 20 replicas is uncertain by 1/√38 ≈ 16 %: 3σ band.
    assert!((c.ratio - 1.0).abs() < 0.5);
    assert_eq!(c.sem, c.within_sem.max(c.between_sem));
    assert!(c.reliable);
    let exact = sem_exact(PHI, n) / (runs.len() as f64).sqrt();
    assert!((c.within_sem / exact - 1.0).abs() < 0.1);
}

#[test]
fn replicas_that_drift_apart_report_the_between_replica_error() {
    // Each run is a good AR(1) series around its own seed-dependent level, as when a slow
    // microstructural mode outlives the run: the within-run SEM cannot see it.
    let n = 20_000;
    let offsets = [0.0, 0.3, -0.25];
    let runs: Vec<SteadyState> = offsets
        .iter()
        .enumerate()
        .map(|(i, off)| {
            let x: Vec<f64> = ar1(PHI, n, 9000 + i as u64)
                .iter()
                .map(|v| v + off)
                .collect();
            autocorrelation_estimate(&x).unwrap()
        })
        .collect();
    let c = combine_replicas(&runs).unwrap();
    let spread = replica_spread(&runs.iter().map(|r| r.mean).collect::<Vec<_>>()).unwrap();
    eprintln!(
        "drifting replicas: within {:.4e}, between {:.4e}, ratio {:.2}",
        c.within_sem, c.between_sem, c.ratio
    );
    assert_eq!(c.source, ErrorSource::BetweenReplicas);
    assert_eq!(c.sem, c.between_sem);
    assert_eq!(c.between_sem, spread.sem);
    assert!(c.ratio > 3.0);
}

#[test]
fn the_yade_replica_case_is_dominated_by_the_scatter() {
    // η_τ of three YADE runs of one state point (measured on Debian's yade 2023.02a before rheodem existed), each with the
    // ~0.015 autocorrelation SEM that a single run claimed.
    let means = [19.17, 19.47, 19.53];
    let runs: Vec<SteadyState> = means
        .iter()
        .map(|&m| SteadyState {
            mean: m,
            sem: 0.015,
            tau_int: 10.0,
            n_eff: 1000.0,
            reliable: true,
            method: Method::Autocorrelation {
                window: 50,
                tau_err: 1.0,
            },
        })
        .collect();
    let c = combine_replicas(&runs).unwrap();
    let m = means.iter().sum::<f64>() / 3.0;
    let sd = (means.iter().map(|v| (v - m).powi(2)).sum::<f64>() / 2.0).sqrt();
    eprintln!(
        "YADE eta_tau replicas: mean {:.3}, between {:.4}, within {:.4}, ratio {:.1}",
        c.mean, c.between_sem, c.within_sem, c.ratio
    );
    assert!((c.mean - m).abs() < 1e-12);
    assert!((c.between_sem - sd / 3f64.sqrt()).abs() < 1e-12);
    assert!((c.within_sem - 0.015 / 3f64.sqrt()).abs() < 1e-12);
    assert_eq!(c.source, ErrorSource::BetweenReplicas);
    assert!(c.ratio > 10.0);
}
