//! Figs. 6 and 7: the soft granular rheology collapse against J and its predictions.

use super::*;

fn draw_sgr_collapse<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    c: &FlowCurves,
    p: &SgrParams,
) -> DrawResult<()>
where
    DB::ErrorType: 'static,
{
    let panels = root.split_evenly((1, 2));
    let groups = by_rate(c);
    let n = groups.len();
    let jr = log_range(c.points.iter().map(|q| q.j));
    for (panel, (is_phi, caption)) in panels.iter().zip([
        (true, "(a) φ/φc(p*) = 1 − aφ J^bφ, Eqs. (6), (8)"),
        (false, "(b) μ/μc(p*) = 1 + aμ J^bμ, Eqs. (7), (9)"),
    ]) {
        let yv = |q: &FlowPoint| {
            if is_phi {
                q.phi / p.phi_c(q.p_star)
            } else {
                q.mu / p.mu_c(q.p_star)
            }
        };
        let model = |j: f64| {
            if is_phi {
                1.0 - p.a_phi * j.powf(p.b_phi)
            } else {
                1.0 + p.a_mu * j.powf(p.b_mu)
            }
        };
        let curve: Vec<(f64, f64)> = (0..=300)
            .map(|k| (jr.start.ln() + (jr.end / jr.start).ln() * k as f64 / 300.0).exp())
            .map(|j| (j, model(j)))
            .filter(|v| v.1 > 0.0)
            .collect();
        let yr_vals: Vec<f64> = c
            .points
            .iter()
            .map(yv)
            .chain(curve.iter().map(|v| v.1))
            .collect();
        macro_rules! draw_points {
            ($chart:expr) => {
                for (k, (g, pts)) in groups.iter().enumerate() {
                    let col = rate_color(k, n);
                    $chart
                        .draw_series(
                            pts.iter()
                                .map(|q| Circle::new((q.j, yv(q)), 4, col.filled())),
                        )?
                        .label(rate_label(*g))
                        .legend(move |(x, y)| Circle::new((x + 10, y), 5, col.filled()));
                }
            };
        }
        let desc = if is_phi {
            "φ / φc(p*)"
        } else {
            "μ / μc(p*)"
        };
        if is_phi {
            let yr = lin_range(yr_vals.iter().copied());
            let mut chart = ChartBuilder::on(panel)
                .caption(caption, (FONT, 24))
                .margin(15)
                .x_label_area_size(55)
                .y_label_area_size(80)
                .build_cartesian_2d(jr.clone().log_scale(), yr)?;
            chart
                .configure_mesh()
                .x_desc("J = 1/η_p")
                .y_desc(desc)
                .label_style((FONT, 18))
                .axis_desc_style((FONT, 22))
                .x_label_formatter(&|v| sci(*v))
                .light_line_style(WHITE)
                .draw()?;
            draw_points!(chart);
            chart
                .draw_series(DashedLineSeries::new(curve, 10, 6, BLACK.stroke_width(3)))?
                .label("Eq. (6)")
                .legend(|(x, y)| {
                    PathElement::new(vec![(x, y), (x + 22, y)], BLACK.stroke_width(3))
                });
            chart
                .configure_series_labels()
                .position(SeriesLabelPosition::LowerLeft)
                .background_style(WHITE.mix(0.85))
                .border_style(BLACK)
                .label_font((FONT, 15))
                .draw()?;
        } else {
            let yr = log_range(yr_vals.iter().copied());
            let mut chart = ChartBuilder::on(panel)
                .caption(caption, (FONT, 24))
                .margin(15)
                .x_label_area_size(55)
                .y_label_area_size(80)
                .build_cartesian_2d(jr.clone().log_scale(), yr.log_scale())?;
            chart
                .configure_mesh()
                .x_desc("J = 1/η_p")
                .y_desc(desc)
                .label_style((FONT, 18))
                .axis_desc_style((FONT, 22))
                .x_label_formatter(&|v| sci(*v))
                .y_label_formatter(&|v| sci(*v))
                .light_line_style(WHITE)
                .draw()?;
            draw_points!(chart);
            chart.draw_series(LineSeries::new(curve, BLACK.stroke_width(3)))?;
        }
    }
    Ok(())
}

/// Fig. 6: the SGR collapse, φ/φc(p*) and μ/μc(p*) against J, with Eq. (6) (dashed) and
/// Eq. (7) (solid).
pub fn sgr_collapse(c: &FlowCurves, p: &SgrParams, out: &Path) -> Result<Vec<PathBuf>> {
    Ok(render!(out, (1700, 750), draw_sgr_collapse(c, p))?)
}

fn draw_sgr_predictions<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    c: &FlowCurves,
    p: &SgrParams,
) -> DrawResult<()>
where
    DB::ErrorType: 'static,
{
    let panels = root.split_evenly((1, 3));
    let groups = by_rate(c);
    let n = groups.len();
    let xr = lin_range(c.points.iter().map(|q| q.phi));
    // Predicted curves per rate on a fine φ grid.
    let curves: Vec<Vec<crate::analysis::sgr::Prediction>> = groups
        .iter()
        .map(|(g, _)| {
            (0..=200)
                .filter_map(|k| {
                    p.predict(xr.start + (xr.end - xr.start) * k as f64 / 200.0, *g)
                        .ok()
                })
                .collect()
        })
        .collect();
    type Getter = fn(&FlowPoint) -> f64;
    type PGetter = fn(&crate::analysis::sgr::Prediction) -> f64;
    let specs: [(&str, &str, Getter, PGetter); 3] = [
        ("(a) normal viscosity", "η_p", |q| q.eta_p, |r| r.eta_p),
        ("(b) shear viscosity", "η_τ", |q| q.eta_tau, |r| r.eta_tau),
        ("(c) friction coefficient", "μ", |q| q.mu, |r| r.mu),
    ];
    for (k, (caption, desc, get, pget)) in specs.iter().enumerate() {
        let yr = log_range(c.points.iter().map(get));
        let mut chart = ChartBuilder::on(&panels[k])
            .caption(*caption, (FONT, 24))
            .margin(15)
            .x_label_area_size(55)
            .y_label_area_size(85)
            .build_cartesian_2d(xr.clone(), yr.clone().log_scale())?;
        chart
            .configure_mesh()
            .x_desc("φ")
            .y_desc(*desc)
            .label_style((FONT, 18))
            .axis_desc_style((FONT, 22))
            .y_label_formatter(&|v| sci(*v))
            .x_label_formatter(&|v| format!("{v:.2}"))
            .light_line_style(WHITE)
            .draw()?;
        for (i, (g, pts)) in groups.iter().enumerate() {
            let col = rate_color(i, n);
            let line: Vec<(f64, f64)> = curves[i]
                .iter()
                .map(|r| (r.phi, pget(r)))
                .filter(|v| v.1 > yr.start && v.1 < yr.end)
                .collect();
            chart
                .draw_series(LineSeries::new(line, col.stroke_width(2)))?
                .label(rate_label(*g))
                .legend(move |(x, y)| {
                    Rectangle::new([(x + 5, y - 5), (x + 15, y + 5)], col.filled())
                });
            chart.draw_series(pts.iter().map(|q| {
                let (x, y) = (q.phi, get(q));
                Rectangle::new([(x - 0.002, y / 1.04), (x + 0.002, y * 1.04)], col.filled())
            }))?;
        }
        if k == 0 {
            chart
                .configure_series_labels()
                .position(SeriesLabelPosition::UpperLeft)
                .background_style(WHITE.mix(0.85))
                .border_style(BLACK)
                .label_font((FONT, 14))
                .draw()?;
        }
    }
    Ok(())
}

/// Fig. 7: SGR predictions (solid lines, Eq. (10) and η_τ = μ η_p) over the data (squares).
pub fn sgr_predictions(c: &FlowCurves, p: &SgrParams, out: &Path) -> Result<Vec<PathBuf>> {
    Ok(render!(out, (2100, 750), draw_sgr_predictions(c, p))?)
}
