//! YADE's NewtonIntegrator arithmetic, bit for bit: gravity, blocked degrees of freedom and
//! fixed bodies (`reference/newton/probe.csv`, written by `yade_scripts/newton_probe.py`).
//!
//! Each row is one sphere of the probe: its state after YADE's step 0, the force and torque of
//! step 1, and its state after step 1, a step with every term of the velocity update at once
//! (force, gravity, the convective term L₁ v, the homothetic velocity and spin of the change
//! L₁ → L₂), with |L dt| ≈ 0.3 so that another order of the operations changes the bits
//! (the small scenes' L dt ≈ 3·10⁻⁵ hides most of them). rheodem's integrator
//! ([`rheodem::engine::integrator::BodyUpdate`]) must give YADE's position, velocity and spin
//! bit for bit for every kind of blockedDOFs.

use std::path::Path;

use rheodem::config::table::read_table_with_text;
use rheodem::engine::cell::PeriodicCell;
use rheodem::engine::integrator::Newton;
use rheodem::engine::particles::BlockedDofs;
use rheodem::vec3::{Mat3, Vec3};

#[test]
fn newton_integrator_matches_yade_bit_for_bit() {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("reference/newton/probe.csv");
    let (table, texts) = read_table_with_text(&path, &["blocked"]).expect("probe.csv");
    let col = |name: &str| {
        table
            .header
            .iter()
            .position(|h| h == name)
            .unwrap_or_else(|| panic!("probe.csv has no column {name}"))
    };
    let vec3 = |row: &[f64], names: [&str; 3]| {
        Vec3::new(row[col(names[0])], row[col(names[1])], row[col(names[2])])
    };
    let mat3 = |row: &[f64], prefix: &str| {
        Mat3::from_fn(|i, j| {
            row[col(&format!(
                "{prefix}_{}{}",
                b"xyz"[i] as char, b"xyz"[j] as char
            ))]
        })
    };
    let mut kinds = std::collections::BTreeSet::new();
    let mut mismatches = Vec::new();
    for (k, row) in table.rows.iter().enumerate() {
        let dofs = BlockedDofs::parse(&texts[0][k]).expect("blocked");
        kinds.insert(dofs.name());
        let gravity = vec3(row, ["gx", "gy", "gz"]);
        let (l1, l2) = (mat3(row, "l1"), mat3(row, "l2"));
        let dt = row[col("dt")];
        let newton = Newton {
            homo_deform: 2,
            prev_vel_grad: l1,
            gravity,
        };
        let mut cell = PeriodicCell::new(Mat3::identity() * 100.0, l2);
        let update = newton.begin(&mut cell, dt, true);
        let body = (row[col("mass")], row[col("inertia")]);
        let push = (vec3(row, ["fx", "fy", "fz"]), vec3(row, ["tx", "ty", "tz"]));
        let mut x = vec3(row, ["x0", "y0", "z0"]);
        let mut v = vec3(row, ["vx0", "vy0", "vz0"]);
        let mut w = vec3(row, ["wx0", "wy0", "wz0"]);
        if dofs.is_free() {
            update.advance(body, push, None, &mut x, &mut v, &mut w);
        } else {
            update.advance_blocked(dofs, body, push, &mut x, &mut v, &mut w);
        }
        let expected = [
            vec3(row, ["x1", "y1", "z1"]),
            vec3(row, ["vx1", "vy1", "vz1"]),
            vec3(row, ["wx1", "wy1", "wz1"]),
        ];
        for (what, (ours, yade)) in ["position", "velocity", "spin"]
            .iter()
            .zip([x, v, w].iter().zip(&expected))
        {
            for a in 0..3 {
                if ours[a].to_bits() != yade[a].to_bits() {
                    mismatches.push(format!(
                        "body {k} (blocked {:?}): {what}[{a}] yade {:e}, rheodem {:e}",
                        dofs.name(),
                        yade[a],
                        ours[a]
                    ));
                }
            }
        }
    }
    assert!(
        table.rows.len() >= 50,
        "probe.csv has {} rows",
        table.rows.len()
    );
    assert!(
        kinds.contains("xyzXYZ") && kinds.contains("") && kinds.len() >= 8,
        "{kinds:?}"
    );
    assert!(
        mismatches.is_empty(),
        "{} of {} values differ from YADE's bits:\n  {}",
        mismatches.len(),
        9 * table.rows.len(),
        mismatches.join("\n  ")
    );
}
