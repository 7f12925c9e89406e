//! Figs. 6 and 7: the soft granular rheology collapse against J and its predictions.

use super::*;
use crate::figure::rich_caption;

/// d ln f / d ln p at p (central difference), the sensitivity of a p*-dependent scale.
fn log_slope(f: impl Fn(f64) -> f64, p: f64) -> f64 {
    let h = 1e-4;
    (f(p * (1.0 + h)).ln() - f(p * (1.0 - h)).ln()) / (((1.0 + h) / (1.0 - h)).ln())
}

/// σ of y = q/s(p*), with σ_q/q = `rel_q` and σ_p*/p* = `rel_p` taken independent:
/// (σ_y/y)² = rel_q² + (d ln s/d ln p* · rel_p)².
fn ratio_sem(y: f64, rel_q: f64, slope: f64, rel_p: f64) -> f64 {
    y.abs() * (rel_q * rel_q + (slope * rel_p).powi(2)).sqrt()
}

fn draw_sgr_collapse<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    c: &FlowCurves,
    p: &SgrParams,
) -> DrawResult<()>
where
    DB::ErrorType: 'static,
{
    let (main, side) = with_legend_strip(root);
    let panels = main.split_evenly((1, 2));
    let groups = by_rate(c);
    let n = groups.len();
    let jr = log_range(c.points.iter().map(|q| q.j));
    let jt = LogTicks::new(&jr);
    for (panel, (is_phi, caption)) in panels.iter().zip([
        (true, "(a) φ/φ_{c}(p*) = 1 − a_{φ} J^{bφ}, Eqs. (6), (8)"),
        (false, "(b) μ/μ_{c}(p*) = 1 + a_{μ} J^{bμ}, Eqs. (7), (9)"),
    ]) {
        // The value and its SEM: φ is set, φc(p*) and μc(p*) carry the error of p*.
        let yv = |q: &FlowPoint| {
            let rel_p = p_star_sem(q) / q.p_star;
            if is_phi {
                let y = q.phi / p.phi_c(q.p_star);
                let slope = log_slope(|x| p.phi_c(x), q.p_star);
                (y, ratio_sem(y, 0.0, slope, rel_p))
            } else {
                let y = q.mu / p.mu_c(q.p_star);
                let slope = log_slope(|x| p.mu_c(x), q.p_star);
                (y, ratio_sem(y, q.mu_sem / q.mu, slope, rel_p))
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
            .map(|q| yv(q).0)
            .chain(curve.iter().map(|v| v.1))
            .collect();
        let desc = if is_phi {
            "φ / φ_{c}(p*)"
        } else {
            "μ / μ_{c}(p*)"
        };
        let below = rich_caption(panel, caption, 22.0)?;
        macro_rules! draw_points {
            ($chart:expr, $floor:expr) => {
                for (k, (_, pts)) in groups.iter().enumerate() {
                    let col = rate_color(k, n);
                    $chart.draw_series(pts.iter().filter_map(|q| {
                        let (y, s) = yv(q);
                        y_bar((q.j, y), s, $floor, col)
                    }))?;
                    $chart.draw_series(
                        pts.iter()
                            .filter_map(|q| x_bar((q.j, yv(q).0), j_sem(q), jr.start, col)),
                    )?;
                    $chart.draw_series(
                        pts.iter()
                            .map(|q| Circle::new((q.j, yv(q).0), 4, col.filled())),
                    )?;
                }
            };
        }
        let x_title = "J = η_{0}γ̇/p = 1/η_{p}";
        if is_phi {
            let yr = lin_range(yr_vals.iter().copied());
            let mut chart = ChartBuilder::on(&below)
                .margin(15)
                .x_label_area_size(60)
                .y_label_area_size(85)
                .build_cartesian_2d(log_axis(jr.clone()), yr.clone())?;
            chart
                .configure_mesh()
                .label_style((FONT, 18))
                .x_label_formatter(&|v| jt.label(*v))
                .light_line_style(WHITE)
                .draw()?;
            axis_titles(
                &below,
                chart.plotting_area(),
                (x_title, desc),
                22.0,
                (45, 70),
            )?;
            draw_points!(chart, f64::NEG_INFINITY);
            chart.draw_series(DashedLineSeries::new(curve, 10, 6, BLACK.stroke_width(3)))?;
        } else {
            let yr = log_range(yr_vals.iter().copied());
            let yt = LogTicks::new(&yr);
            let mut chart = ChartBuilder::on(&below)
                .margin(15)
                .x_label_area_size(60)
                .y_label_area_size(85)
                .build_cartesian_2d(log_axis(jr.clone()), log_axis(yr.clone()))?;
            chart
                .configure_mesh()
                .label_style((FONT, 18))
                .x_label_formatter(&|v| jt.label(*v))
                .y_label_formatter(&|v| yt.label(*v))
                .light_line_style(WHITE)
                .draw()?;
            axis_titles(
                &below,
                chart.plotting_area(),
                (x_title, desc),
                22.0,
                (45, 70),
            )?;
            draw_points!(chart, yr.start);
            chart.draw_series(LineSeries::new(curve, BLACK.stroke_width(3)))?;
        }
    }
    let mut entries = rate_entries(&groups);
    entries.push((Mark::Dashed(BLACK), "Eq. (6)".into()));
    entries.push((Mark::Line(BLACK), "Eq. (7)".into()));
    legend(&side, (6, 60), Some("data ± 1 SEM"), &entries, 16.0)?;
    Ok(())
}

/// Fig. 6: the SGR collapse, φ/φc(p*) and μ/μc(p*) against J with their SEMs (from those of
/// μ and p*), with Eq. (6) (dashed) and Eq. (7) (solid).
pub fn sgr_collapse(
    c: &FlowCurves,
    p: &SgrParams,
    out: &Path,
    fig: &FigureOptions,
) -> Result<Vec<PathBuf>> {
    Ok(render!(out, (1900, 750), fig, draw_sgr_collapse(c, p))?)
}

fn draw_sgr_predictions<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    c: &FlowCurves,
    p: &SgrParams,
) -> DrawResult<()>
where
    DB::ErrorType: 'static,
{
    let (main, side) = with_legend_strip(root);
    let panels = main.split_evenly((1, 3));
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
    type Getter = fn(&FlowPoint) -> (f64, f64);
    type PGetter = fn(&crate::analysis::sgr::Prediction) -> f64;
    let specs: [(&str, &str, Getter, PGetter); 3] = [
        (
            "(a) normal viscosity",
            "η_{p} = p / η_{0}γ̇",
            |q| (q.eta_p, q.eta_p_sem),
            |r| r.eta_p,
        ),
        (
            "(b) shear viscosity",
            "η_{τ} = τ / η_{0}γ̇",
            |q| (q.eta_tau, q.eta_tau_sem),
            |r| r.eta_tau,
        ),
        (
            "(c) friction coefficient",
            "μ = η_{τ} / η_{p}",
            |q| (q.mu, q.mu_sem),
            |r| r.mu,
        ),
    ];
    for (k, (caption, desc, get, pget)) in specs.iter().enumerate() {
        let yr = log_range(c.points.iter().map(|q| get(q).0));
        let yt = LogTicks::new(&yr);
        let mut chart = ChartBuilder::on(&panels[k])
            .caption(*caption, (FONT, 24))
            .margin(15)
            .x_label_area_size(60)
            .y_label_area_size(90)
            .build_cartesian_2d(xr.clone(), log_axis(yr.clone()))?;
        chart
            .configure_mesh()
            .label_style((FONT, 18))
            .y_label_formatter(&|v| yt.label(*v))
            .x_label_formatter(&|v| format!("{v:.2}"))
            .light_line_style(WHITE)
            .draw()?;
        axis_titles(
            &panels[k],
            chart.plotting_area(),
            ("φ", desc),
            22.0,
            (45, 75),
        )?;
        for (i, (_, pts)) in groups.iter().enumerate() {
            let col = rate_color(i, n);
            let line: Vec<(f64, f64)> = curves[i].iter().map(|r| (r.phi, pget(r))).collect();
            for stretch in stretches_inside(&line, &yr) {
                chart.draw_series(LineSeries::new(stretch, col.stroke_width(2)))?;
            }
            chart.draw_series(pts.iter().filter_map(|q| {
                let (y, s) = get(q);
                y_bar((q.phi, y), s, yr.start, col)
            }))?;
            chart.draw_series(pts.iter().map(|q| {
                EmptyElement::at((q.phi, get(q).0))
                    + Rectangle::new([(-4, -4), (4, 4)], col.filled())
            }))?;
        }
    }
    let mut entries: Vec<(Mark, String)> = rate_entries(&groups)
        .into_iter()
        .map(|(m, l)| match m {
            Mark::DotBar(c) => (Mark::Square(c), l),
            other => (other, l),
        })
        .collect();
    entries.push((Mark::Blank, String::new()));
    entries.push((Mark::Blank, "squares: data ± 1 SEM".into()));
    entries.push((Mark::Blank, "lines: Eq. (10) and".into()));
    entries.push((Mark::Blank, "η_{τ} = μ η_{p}, same colour".into()));
    legend(&side, (6, 60), None, &entries, 16.0)?;
    Ok(())
}

/// Fig. 7: SGR predictions (solid lines, Eq. (10) and η_τ = μ η_p) over the data (squares with
/// their SEMs).
pub fn sgr_predictions(
    c: &FlowCurves,
    p: &SgrParams,
    out: &Path,
    fig: &FigureOptions,
) -> Result<Vec<PathBuf>> {
    Ok(render!(out, (2200, 750), fig, draw_sgr_predictions(c, p))?)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_scale_error_adds_in_quadrature() {
        // s ∝ p^0.5: d ln s / d ln p = 0.5.
        assert!((log_slope(|p| p.sqrt(), 3e-4) - 0.5).abs() < 1e-9);
        // 3 % of q and 0.5 × 8 % of p*: 5 % of y.
        assert!((ratio_sem(2.0, 0.03, 0.5, 0.08) - 0.1).abs() < 1e-12);
    }
}
