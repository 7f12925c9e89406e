//! Fig. 5: the rate-exponent maps R_τ and R_p over (φ, γ̇*).

use super::*;

fn map_panel<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    pts: &[ExponentPoint],
    tau: bool,
    phi_c: f64,
    caption: &str,
) -> DrawResult<()>
where
    DB::ErrorType: 'static,
{
    let phis = distinct(pts.iter().map(|p| p.phi));
    let rates = distinct(pts.iter().map(|p| p.gdot_star));
    // Cell edges: midpoints (φ linear, γ̇* logarithmic).
    let edges = |v: &[f64], log: bool| -> Vec<f64> {
        let t: Vec<f64> = v.iter().map(|x| if log { x.ln() } else { *x }).collect();
        let n = t.len();
        let mut e = Vec::with_capacity(n + 1);
        let step0 = if n > 1 { t[1] - t[0] } else { 1.0 };
        let step1 = if n > 1 { t[n - 1] - t[n - 2] } else { 1.0 };
        e.push(t[0] - step0 / 2.0);
        for k in 1..n {
            e.push(0.5 * (t[k - 1] + t[k]));
        }
        e.push(t[n - 1] + step1 / 2.0);
        e.into_iter()
            .map(|x| if log { x.exp() } else { x })
            .collect()
    };
    let xe = edges(&phis, false);
    let ye = edges(&rates, true);
    let ticks = LogTicks::new(&(ye[0]..ye[ye.len() - 1]));
    let mut chart = ChartBuilder::on(area)
        .caption(caption, (FONT, 24))
        .margin(12)
        .x_label_area_size(55)
        .y_label_area_size(85)
        .build_cartesian_2d(
            xe[0]..xe[xe.len() - 1],
            (ye[0]..ye[ye.len() - 1]).log_scale(),
        )?;
    chart
        .configure_mesh()
        .disable_mesh()
        .label_style((FONT, 17))
        .y_label_formatter(&|v| ticks.label(*v))
        .x_label_formatter(&|v| format!("{v:.3}"))
        .draw()?;
    axis_titles(area, chart.plotting_area(), ("φ", "γ̇*"), 22.0, (42, 70))?;
    let idx = |v: &[f64], x: f64| {
        v.iter()
            .position(|y| (y - x).abs() <= 1e-12 * x.abs().max(1e-300))
    };
    let mut grid = vec![vec![f64::NAN; rates.len()]; phis.len()];
    for p in pts {
        if let (Some(i), Some(j)) = (idx(&phis, p.phi), idx(&rates, p.gdot_star)) {
            grid[i][j] = if tau { p.r_tau } else { p.r_p };
        }
    }
    for i in 0..phis.len() {
        for j in 0..rates.len() {
            let r = grid[i][j];
            if r.is_finite() {
                chart.draw_series(std::iter::once(Rectangle::new(
                    [(xe[i], ye[j]), (xe[i + 1], ye[j + 1])],
                    r_color(r).filled(),
                )))?;
            }
        }
    }
    // Regime boundaries: cell edges where R crosses 0.25 or 0.75.
    let crosses = |a: f64, b: f64, level: f64| (a - level) * (b - level) < 0.0;
    for level in [THINNING_LOW, THINNING_HIGH] {
        let style = BLACK.stroke_width(if level == THINNING_LOW { 3 } else { 2 });
        for i in 0..phis.len() {
            for j in 0..rates.len() {
                let r = grid[i][j];
                if i + 1 < phis.len() && crosses(r, grid[i + 1][j], level) {
                    chart.draw_series(std::iter::once(PathElement::new(
                        vec![(xe[i + 1], ye[j]), (xe[i + 1], ye[j + 1])],
                        style,
                    )))?;
                }
                if j + 1 < rates.len() && crosses(r, grid[i][j + 1], level) {
                    chart.draw_series(std::iter::once(PathElement::new(
                        vec![(xe[i], ye[j + 1]), (xe[i + 1], ye[j + 1])],
                        style,
                    )))?;
                }
            }
        }
    }
    if phi_c > xe[0] && phi_c < xe[xe.len() - 1] {
        chart.draw_series(std::iter::once(TriangleMarker::new(
            (phi_c, ye[0] * (ye[ye.len() - 1] / ye[0]).powf(0.03)),
            14,
            MODEL_BLUE.filled(),
        )))?;
    }
    Ok(())
}

fn draw_maps<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    sets: &[(String, Vec<ExponentPoint>)],
    phi_c: f64,
) -> DrawResult<()>
where
    DB::ErrorType: 'static,
{
    let (w, _) = root.dim_in_pixel();
    let (main, bar) = root.split_horizontally(w - 130);
    let panels = main.split_evenly((sets.len(), 2));
    let letters = ["a", "b", "c", "d", "e", "f", "g", "h"];
    for (k, (name, pts)) in sets.iter().enumerate() {
        let la = letters.get(2 * k).unwrap_or(&"");
        let lb = letters.get(2 * k + 1).unwrap_or(&"");
        map_panel(
            &panels[2 * k],
            pts,
            true,
            phi_c,
            &format!("({la}) R of τ*, {name}"),
        )?;
        map_panel(
            &panels[2 * k + 1],
            pts,
            false,
            phi_c,
            &format!("({lb}) R of p*, {name}"),
        )?;
    }
    // Colour bar.
    let mut cb = ChartBuilder::on(&bar)
        .margin_top(60)
        .margin_bottom(60)
        .margin_right(20)
        .y_label_area_size(60)
        .caption("R", (FONT, 24))
        .build_cartesian_2d(0.0..1.0, 0.0..4.0)?;
    // y in quarters of R, so that the ticks fall on 0, 0.25, 0.5, 0.75, 1.
    cb.configure_mesh()
        .disable_mesh()
        .disable_x_axis()
        .y_labels(5)
        .label_style((FONT, 18))
        .y_label_formatter(&|v| format!("{:.2}", v / 4.0))
        .draw()?;
    cb.draw_series((0..100).map(|k| {
        let r = k as f64 / 100.0;
        Rectangle::new(
            [(0.0, 4.0 * r), (1.0, 4.0 * r + 0.04)],
            r_color(r + 0.005).filled(),
        )
    }))?;
    for level in [THINNING_LOW, THINNING_HIGH] {
        cb.draw_series(std::iter::once(PathElement::new(
            vec![(0.0, 4.0 * level), (1.0, 4.0 * level)],
            BLACK.stroke_width(2),
        )))?;
    }
    Ok(())
}

/// Fig. 5: maps of R_τ (left) and R_p (right), one row per data set, with the regime
/// boundaries R = 0.25 (thick) and 0.75 (thin) and φc marked by a blue triangle.
pub fn exponent_maps(
    sets: &[(String, Vec<ExponentPoint>)],
    phi_c: f64,
    out: &Path,
    fig: &FigureOptions,
) -> Result<Vec<PathBuf>> {
    if sets.is_empty() || sets.iter().any(|s| s.1.is_empty()) {
        return Err(AnalysisError::Degenerate("exponent maps: no data".into()));
    }
    let h = 620 * sets.len() as u32;
    Ok(render!(out, (1600, h), fig, draw_maps(sets, phi_c))?)
}
