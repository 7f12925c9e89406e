//! The charts' numbers that the guide (docs/choosing-a-method.md) relies on: orders of
//! convergence read from the work-precision data, points deep inside each region of the
//! stability maps, the boundaries between them, and the `rheodem chart` command line.
//! Nothing here is timed.

use std::path::Path;

use assert_cmd::Command;
use rheodem::charts::pair::stability::{self, Class};
use rheodem::charts::pair::work_precision::{self, WorkPrecisionOptions};
use rheodem::charts::pair::{all_methods, stiff_methods, Method, THETAS};
use rheodem::law::Resolution;

fn method(r: i64, theta: f64) -> Method {
    Method {
        resolution: Resolution::from_index(r).unwrap(),
        theta,
        keps: 1.0,
    }
}

fn motion(name: &str) -> rheodem::charts::pair::Motion {
    work_precision::canonical_motions()
        .into_iter()
        .find(|m| m.name == name)
        .unwrap()
}

#[test]
fn orders_on_the_smooth_squeeze_are_one_for_backward_euler_and_two_for_the_trapezoid() {
    let opts = WorkPrecisionOptions::quick();
    let pts = work_precision::run(&[motion("squeeze")], &opts).unwrap();
    for m in all_methods() {
        let p = work_precision::fit_order(&pts, "squeeze", &m, 7, 11).unwrap();
        // θ = 0.55 is first order: its error constant is (θ − ½) times smaller, not its order.
        let expect = if m.theta == 0.5 { 2.0 } else { 1.0 };
        assert!(
            (p - expect).abs() < 0.05,
            "{}: order {p} (expected {expect})",
            m.label()
        );
    }
    // And the errors themselves: θ = 0.5 at 2^11 steps (dt = 3.9e-3 τ) is below 1e-5.
    let fine = pts
        .iter()
        .find(|p| p.method == method(0, 0.5) && p.steps == 1 << 11)
        .unwrap();
    assert!(fine.error < 1e-5, "{}", fine.error);
}

#[test]
fn resolutions_one_and_two_apply_no_roll_torque_below_one_radius() {
    let opts = WorkPrecisionOptions::quick();
    let pts = work_precision::run(&[motion("roll")], &opts).unwrap();
    let finest = 1 << opts.levels.1;
    for m in all_methods() {
        let p = pts
            .iter()
            .find(|p| p.method == m && p.steps == finest)
            .unwrap();
        if m.resolution.uses_log_gap() {
            assert!(
                (p.errors.torque - 1.0).abs() < 1e-6,
                "{}: torque error {}",
                m.label(),
                p.errors.torque
            );
        } else {
            assert!(p.errors.torque < 1e-3, "{}: {}", m.label(), p.errors.torque);
        }
    }
}

#[test]
fn sliding_is_first_order_whatever_theta() {
    // The tangential force is backward Euler in every resolution.
    let opts = WorkPrecisionOptions::quick();
    let pts = work_precision::run(&[motion("slide")], &opts).unwrap();
    for m in all_methods().into_iter().chain(stiff_methods()) {
        let p = work_precision::fit_order(&pts, "slide", &m, 7, 11).unwrap();
        assert!((p - 1.0).abs() < 0.05, "{}: order {p}", m.label());
    }
}

fn class_at(m: &Method, x: f64, y: f64, speed: f64) -> (Class, f64, String) {
    let p = stability::evaluate(m, x, y, speed, 1e-10).unwrap();
    (p.class, p.error, p.reason)
}

#[test]
fn points_deep_inside_each_region_of_the_stability_maps() {
    let cases: [(Method, f64, f64, f64, Class, &str); 8] = [
        // Tiny dt: resolution 0 is accurate.
        (method(0, 0.55), 1e-3, 0.1, 1e-3, Class::Accurate, ""),
        // dt = τ: backward Euler is far off, but nothing breaks.
        (method(0, 1.0), 1.0, 0.1, 1e-3, Class::Inaccurate, ""),
        // Huge dt with a fast approach: resolution 0 falls back to backward Euler.
        (
            method(0, 0.5),
            1e3,
            0.1,
            1e-1,
            Class::Capped,
            "minimal sub-step",
        ),
        // Resolution 3 has no fallback: a negative discriminant gives NaN.
        (
            method(3, 0.5),
            1e2,
            0.1,
            1e-1,
            Class::Failed,
            "not a number",
        ),
        // Resolution 2 at tiny dt: the residual is scaled by 1/dt, the tolerance is absolute.
        (
            method(2, 1.0),
            1e-3,
            1.0,
            1e-2,
            Class::Capped,
            "max iterations",
        ),
        // Resolution 2 at large dt: no finite bracket.
        (method(2, 0.5), 1e2, 0.01, 1e-2, Class::Failed, "bracket"),
        // Resolution 1 at huge dt: Newton sub-steps down to its cap.
        (
            method(1, 0.5),
            1e3,
            0.1,
            1e-1,
            Class::Capped,
            "max sub-stepping",
        ),
        // Stiff asperities cannot hold a gap well below 2εa.
        (
            stiff_methods()[2],
            1e-2,
            1e-3,
            1e-2,
            Class::Unreachable,
            "overlap",
        ),
    ];
    for (m, x, y, s, class, why) in cases {
        let (c, e, reason) = class_at(&m, x, y, s);
        assert_eq!(
            c,
            class,
            "{} at dt/tau = {x}, u0/a = {y}, u_EHD = {s}: error {e}, {reason}",
            m.label()
        );
        assert!(
            reason.contains(why),
            "{}: {reason:?} lacks {why:?}",
            m.label()
        );
    }
}

#[test]
fn accuracy_boundaries_out_of_contact_follow_the_order_of_each_theta() {
    // Slow approach from u0 = 0.1a: the error at fixed dt/τ does not depend on the gap out of
    // contact (the gap equation is scale-free there), and the boundary error = 1e-3 sits
    // between these points.
    let brackets: [(f64, f64, f64); 3] =
        [(0.5, 0.1, 0.178), (0.55, 0.0316, 0.1), (1.0, 3.16e-3, 1e-2)];
    for r in [0, 1, 3] {
        for (theta, below, above) in brackets {
            let m = method(r, theta);
            let (c0, e0, _) = class_at(&m, below, 0.1, 1e-3);
            let (c1, e1, _) = class_at(&m, above, 0.1, 1e-3);
            assert_eq!(c0, Class::Accurate, "{} at {below}: {e0}", m.label());
            assert_eq!(c1, Class::Inaccurate, "{} at {above}: {e1}", m.label());
        }
    }
    // At a ten times smaller gap, still out of contact, the same boundary for resolution 0.
    for (theta, below, above) in brackets {
        let m = method(0, theta);
        assert_eq!(class_at(&m, below, 0.01, 1e-3).0, Class::Accurate);
        assert_eq!(class_at(&m, above, 0.01, 1e-3).0, Class::Inaccurate);
    }
}

#[test]
fn a_violent_approach_moves_the_boundary_to_where_one_step_closes_the_gap() {
    // u_EHD = 0.1a: at u0 = 1e-3 a the approach speed closes the gap in about 1e-3 τ(u0); the
    // trapezoid, accurate up to dt ≈ 0.1 τ in a slow approach, is no longer accurate at 0.01 τ.
    let m = method(0, 0.5);
    assert_eq!(class_at(&m, 1e-2, 1e-3, 1e-3).0, Class::Accurate);
    assert_eq!(class_at(&m, 1e-2, 1e-3, 1e-1).0, Class::Inaccurate);
}

#[test]
fn the_yade_fallback_reference_case_is_capped() {
    let path =
        Path::new(env!("CARGO_MANIFEST_DIR")).join("reference/pair/substep_fallback_res0.toml");
    let case =
        rheodem::config::PairCase::from_toml(&std::fs::read_to_string(path).unwrap()).unwrap();
    let run = rheodem::drive::pair::run_pair(&case).unwrap();
    assert!(stability::hit_cap(&run.events));
    assert_eq!(run.events.min_sub_step, 2);
}

#[test]
fn growing_energy_during_the_hold_fails_a_point() {
    let m = method(0, 0.5);
    let model = rheodem::charts::pair::reference::ContinuousModel::for_method(&m);
    let case = stability::test_case(&model, 1e-2, 0.1, 1e-3).unwrap();
    let mut tr = rheodem::charts::pair::run_law(&m, &case.motion, case.steps);
    assert_eq!(stability::classify(&tr, 0.0, &case).0, Class::Accurate);
    // The same trace drifting away from rest during the hold.
    let last = tr.u.len() - 1;
    let d0 = (tr.u[case.hold_from] - case.u_rest)
        .abs()
        .max(1e-6 * case.u_rest);
    tr.u[last] = case.u_rest + 10.0 * d0;
    let (c, why) = stability::classify(&tr, 0.0, &case);
    assert_eq!(c, Class::Failed);
    assert!(why.contains("growing energy"), "{why}");
}

#[test]
fn thetas_and_methods_are_the_issue_s() {
    assert_eq!(THETAS, [0.5, 0.55, 1.0]);
    assert_eq!(all_methods().len(), 12);
    assert!(stiff_methods()
        .iter()
        .all(|m| m.keps == 5e4 && m.resolution == Resolution::Exact));
}

fn rheodem() -> Command {
    Command::cargo_bin("rheodem").unwrap()
}

#[test]
fn chart_commands_write_csv_png_and_svg() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("wp");
    let o = rheodem()
        .args(["chart", "work-precision", "--quick", "--out"])
        .arg(&out)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let stdout = String::from_utf8_lossy(&o.stdout);
    assert!(stdout.contains("orders of convergence"), "{stdout}");
    let mut names = vec!["work_precision.csv".to_string(), "orders.csv".to_string()];
    for m in work_precision::canonical_motions() {
        for ext in ["png", "svg"] {
            names.push(format!("work_precision_{}.{ext}", m.name));
        }
    }
    names.push("work_precision_keps5e4.png".into());
    names.push("work_precision_keps5e4.svg".into());
    for n in &names {
        let f = out.join(n);
        assert!(f.metadata().map(|m| m.len() > 1000).unwrap_or(false), "{n}");
    }
    let csv = std::fs::read_to_string(out.join("work_precision.csv")).unwrap();
    // 6 motions x 12 methods + 4 contact motions x 3 stiff ones, 10 levels each.
    assert_eq!(csv.lines().count(), 1 + (6 * 12 + 4 * 3) * 10);
    assert!(csv
        .lines()
        .next()
        .unwrap()
        .starts_with("motion,method,resolution,theta,keps,steps"));

    let out = dir.path().join("st");
    let o = rheodem()
        .args(["chart", "stability", "--quick", "--speeds", "1e-2", "--out"])
        .arg(&out)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    for n in [
        "stability.csv",
        "stability_boundaries.csv",
        "stability_uehd1e-2.png",
        "stability_uehd1e-2.svg",
    ] {
        assert!(
            out.join(n)
                .metadata()
                .map(|m| m.len() > 500)
                .unwrap_or(false),
            "{n}"
        );
    }
    let csv = std::fs::read_to_string(out.join("stability.csv")).unwrap();
    // 15 methods x (13 dt x 9 gaps) on the quick grid.
    assert_eq!(csv.lines().count(), 1 + 15 * 13 * 9);
    for class in ["accurate", "inaccurate", "capped", "failed", "unreachable"] {
        assert!(csv.contains(&format!(",{class},")), "no {class} point");
    }
}

#[test]
fn bad_speeds_exit_2_with_one_line() {
    let dir = tempfile::tempdir().unwrap();
    let o = rheodem()
        .args(["chart", "stability", "--speeds", "0.01,-1", "--out"])
        .arg(dir.path())
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(2));
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(err.lines().count(), 1, "{err}");
    assert!(err.contains("--speeds"), "{err}");
}
