//! Figs. 3 and 4, the scaling collapse of p* and τ*, and the scan of the fit against γ̇*_max
//! (Sec. V).

use super::*;

fn collapse_panel<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    c: &FlowCurves,
    p: &ScalingParams,
    f_range: Option<(f64, f64)>,
    q: Quantity,
    corrected: bool,
    (caption, legend): (&str, bool),
) -> DrawResult<()>
where
    DB::ErrorType: 'static,
{
    let name = match q {
        Quantity::Tau => "τ*",
        Quantity::P => "p*",
    };
    let raw = |pt: &FlowPoint| match q {
        Quantity::Tau => pt.eta_tau * pt.gdot_star,
        Quantity::P => pt.eta_p * pt.gdot_star,
    };
    let scaled = |pt: &FlowPoint| {
        let g = pt.gdot_star;
        let x = p.x(pt.phi, g);
        let mut v = raw(pt);
        if corrected {
            v -= g.powf(p.y_over_znu + p.omega_over_z) * p.g(q, x);
        }
        (x, v / g.powf(p.y_over_znu))
    };
    let groups = by_rate(c);
    let all: Vec<(f64, f64)> = c.points.iter().map(scaled).filter(|v| v.1 > 0.0).collect();
    let xr = lin_range(all.iter().map(|v| v.0));
    let yr = log_range(all.iter().map(|v| v.1));
    let y_desc = if corrected {
        format!("[{name} − γ˙*^(y/zν+ω/z) g(x)] / γ˙*^(y/zν)")
    } else {
        format!("{name} / γ˙*^(y/zν)")
    };
    let mut chart = ChartBuilder::on(area)
        .caption(caption, (FONT, 26))
        .margin(15)
        .x_label_area_size(55)
        .y_label_area_size(85)
        .build_cartesian_2d(xr.clone(), yr.clone().log_scale())?;
    chart
        .configure_mesh()
        .x_desc("x = (φ − φc) / γ˙*^(1/zν)")
        .y_desc(y_desc)
        .label_style((FONT, 18))
        .axis_desc_style((FONT, 22))
        .y_label_formatter(&|v| sci(*v))
        .light_line_style(WHITE)
        .draw()?;
    let n = groups.len();
    for (k, (g, pts)) in groups.iter().enumerate() {
        let col = rate_color(k, n);
        chart
            .draw_series(
                pts.iter()
                    .map(scaled)
                    .filter(|v| v.1 > 0.0)
                    .map(|v| Circle::new(v, 4, col.filled())),
            )?
            .label(rate_label(*g))
            .legend(move |(x, y)| Circle::new((x + 10, y), 5, col.filled()));
    }
    // f(x) only where it was fitted: an exp-polynomial diverges outside.
    let (f0, f1) = f_range.map_or((xr.start, xr.end), |(a, b)| {
        (a.max(xr.start), b.min(xr.end))
    });
    let curve: Vec<(f64, f64)> = (0..=300)
        .map(|k| f0 + (f1 - f0) * k as f64 / 300.0)
        .map(|x| (x, p.f(q, x)))
        .filter(|v| v.1 > yr.start && v.1 < yr.end)
        .collect();
    chart
        .draw_series(LineSeries::new(curve, BLACK.stroke_width(2)))?
        .label("fitted f(x)")
        .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 22, y)], BLACK.stroke_width(2)));
    chart
        .draw_series(DashedLineSeries::new(
            vec![(0.0, yr.start), (0.0, yr.end)],
            6,
            6,
            PHI_C_GREEN.stroke_width(2),
        ))?
        .label("x = 0 (φ = φc)")
        .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 22, y)], PHI_C_GREEN.stroke_width(2)));
    if legend {
        chart
            .configure_series_labels()
            .position(SeriesLabelPosition::UpperLeft)
            .background_style(WHITE.mix(0.85))
            .border_style(BLACK)
            .label_font((FONT, 15))
            .draw()?;
    }
    // Inset: the unscaled flow curves, 𝒫 against γ̇* per φ.
    let (w, h) = area.dim_in_pixel();
    let inset = area.margin(h as i32 * 52 / 100, 80, w as i32 * 58 / 100, 30);
    inset.fill(&WHITE)?;
    let phis = distinct(c.points.iter().map(|p| p.phi));
    let gr = log_range(c.points.iter().map(|p| p.gdot_star));
    let vr = log_range(c.points.iter().map(raw));
    let mut ic = ChartBuilder::on(&inset)
        .caption("unscaled; colour φ: low green → high magenta", (FONT, 14))
        .margin(4)
        .x_label_area_size(34)
        .y_label_area_size(62)
        .build_cartesian_2d(gr.log_scale(), vr.log_scale())?;
    ic.configure_mesh()
        .x_desc("γ˙*")
        .y_desc(name)
        .label_style((FONT, 13))
        .axis_desc_style((FONT, 15))
        .x_label_formatter(&|v| sci(*v))
        .y_label_formatter(&|v| sci(*v))
        .x_labels(4)
        .y_labels(4)
        .light_line_style(WHITE)
        .draw()?;
    let nphi = phis.len();
    for (k, phi) in phis.iter().enumerate() {
        let mut pts: Vec<(f64, f64)> = c
            .points
            .iter()
            .filter(|p| (p.phi - phi).abs() <= 1e-12)
            .map(|p| (p.gdot_star, raw(p)))
            .collect();
        pts.sort_by(|a, b| a.0.partial_cmp(&b.0).unwrap());
        let t = if nphi > 1 {
            k as f64 / (nphi - 1) as f64
        } else {
            0.0
        };
        let col = r_color(1.0 - t);
        ic.draw_series(LineSeries::new(pts, col.stroke_width(2)))?;
    }
    Ok(())
}

fn draw_collapse<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    c: &FlowCurves,
    p: &ScalingParams,
    f_range: Option<(f64, f64)>,
    corrected: bool,
    title: &str,
) -> DrawResult<()>
where
    DB::ErrorType: 'static,
{
    let root = if title.is_empty() {
        root.clone()
    } else {
        root.titled(title, (FONT, 28))?
    };
    let panels = root.split_evenly((1, 2));
    let note = format!(
        "φc = {:.4}, y/zν = {:.3}, 1/zν = {:.3}",
        p.phi_c, p.y_over_znu, p.one_over_znu
    );
    collapse_panel(
        &panels[0],
        c,
        p,
        f_range,
        Quantity::P,
        corrected,
        (&format!("(a) pressure   [{note}]"), true),
    )?;
    collapse_panel(
        &panels[1],
        c,
        p,
        f_range,
        Quantity::Tau,
        corrected,
        ("(b) shear stress", false),
    )?;
    Ok(())
}

/// Figs. 3 and 4: the scaling collapse of p* and τ*, without (default) or with the fitted
/// corrections removed, the fitted f(x) over `f_range` (the x range it was fitted on), and an
/// inset of the unscaled flow curves.
pub fn collapse(
    c: &FlowCurves,
    p: &ScalingParams,
    f_range: Option<(f64, f64)>,
    corrected: bool,
    title: &str,
    out: &Path,
) -> Result<Vec<PathBuf>> {
    Ok(render!(
        out,
        (1700, 780),
        draw_collapse(c, p, f_range, corrected, title)
    )?)
}

fn draw_scan<DB: DrawingBackend>(root: &DrawingArea<DB, Shift>, rows: &[ScanRow]) -> DrawResult<()>
where
    DB::ErrorType: 'static,
{
    let panels = root.split_evenly((1, 2));
    let xr = log_range(rows.iter().map(|r| r.gdot_max));
    let yr = lin_range(rows.iter().map(|r| r.chi2_dof).chain([0.0, 1.0]));
    let mut chart = ChartBuilder::on(&panels[0])
        .caption("(a) χ²/DOF against γ˙*_max", (FONT, 24))
        .margin(15)
        .x_label_area_size(55)
        .y_label_area_size(80)
        .build_cartesian_2d(xr.clone().log_scale(), yr)?;
    chart
        .configure_mesh()
        .x_desc("γ˙*_max")
        .y_desc("χ²/DOF")
        .label_style((FONT, 18))
        .axis_desc_style((FONT, 22))
        .x_label_formatter(&|v| sci(*v))
        .y_label_formatter(&|v| format!("{v:.2}"))
        .draw()?;
    let pts: Vec<(f64, f64)> = rows.iter().map(|r| (r.gdot_max, r.chi2_dof)).collect();
    chart.draw_series(DashedLineSeries::new(
        vec![(xr.start, 1.0), (xr.end, 1.0)],
        8,
        6,
        PHI_C_GREEN.stroke_width(2),
    ))?;
    chart.draw_series(LineSeries::new(pts.clone(), BLACK.stroke_width(2)))?;
    chart.draw_series(pts.iter().map(|&v| Circle::new(v, 5, BLACK.filled())))?;
    let yr2 = lin_range(
        rows.iter()
            .flat_map(|r| [r.values[1], r.values[2], r.values[3]]),
    );
    let mut chart = ChartBuilder::on(&panels[1])
        .caption("(b) exponents against γ˙*_max", (FONT, 24))
        .margin(15)
        .x_label_area_size(55)
        .y_label_area_size(80)
        .build_cartesian_2d(xr.log_scale(), yr2)?;
    chart
        .configure_mesh()
        .x_desc("γ˙*_max")
        .y_desc("exponent")
        .light_line_style(WHITE)
        .label_style((FONT, 18))
        .axis_desc_style((FONT, 22))
        .x_label_formatter(&|v| sci(*v))
        .draw()?;
    for (k, name, col) in [(1, "y/zν", RED), (2, "1/zν", BLUE), (3, "ω/z", PHI_C_GREEN)] {
        let pts: Vec<(f64, f64)> = rows.iter().map(|r| (r.gdot_max, r.values[k])).collect();
        chart
            .draw_series(LineSeries::new(pts.clone(), col.stroke_width(2)))?
            .label(name)
            .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 22, y)], col.stroke_width(2)));
        chart.draw_series(pts.iter().map(|&v| Circle::new(v, 5, col.filled())))?;
    }
    chart
        .configure_series_labels()
        .position(SeriesLabelPosition::UpperRight)
        .background_style(WHITE.mix(0.85))
        .border_style(BLACK)
        .label_font((FONT, 18))
        .draw()?;
    Ok(())
}

/// χ²/DOF and the exponents of the critical-scaling fit against γ̇*_max.
pub fn scan(rows: &[ScanRow], out: &Path) -> Result<Vec<PathBuf>> {
    if rows.is_empty() {
        return Err(AnalysisError::Degenerate("scan plot: no rows".into()));
    }
    Ok(render!(out, (1600, 700), draw_scan(rows))?)
}
