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
    caption: &str,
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
    // σ of τ* = η_τγ̇* and p* = η_pγ̇*; the scaling and the correction are exact.
    let raw_sem = |pt: &FlowPoint| match q {
        Quantity::Tau => pt.eta_tau_sem * pt.gdot_star,
        Quantity::P => pt.eta_p_sem * pt.gdot_star,
    };
    let scaled_sem = |pt: &FlowPoint| raw_sem(pt) / pt.gdot_star.powf(p.y_over_znu);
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
        format!("[{name} − γ̇*^{{y/zν+ω/z}} g(x)] / γ̇*^{{y/zν}}")
    } else {
        format!("{name} / γ̇*^{{y/zν}}")
    };
    let ticks = LogTicks::new(&yr);
    let mut chart = ChartBuilder::on(area)
        .caption(caption, (FONT, 24))
        .margin(15)
        .x_label_area_size(60)
        .y_label_area_size(95)
        .build_cartesian_2d(xr.clone(), log_axis(yr.clone()))?;
    chart
        .configure_mesh()
        .label_style((FONT, 18))
        .y_label_formatter(&|v| ticks.label(*v))
        .x_label_formatter(&|v| linear_label(*v))
        .light_line_style(WHITE)
        .draw()?;
    axis_titles(
        area,
        chart.plotting_area(),
        ("x = (φ − φ_{c}) / γ̇*^{1/zν}", &y_desc),
        22.0,
        (45, 78),
    )?;
    let n = groups.len();
    for (k, (_, pts)) in groups.iter().enumerate() {
        let col = rate_color(k, n);
        let shown: Vec<&FlowPoint> = pts.iter().filter(|pt| scaled(pt).1 > 0.0).collect();
        chart.draw_series(
            shown
                .iter()
                .filter_map(|pt| y_bar(scaled(pt), scaled_sem(pt), yr.start, col)),
        )?;
        chart.draw_series(
            shown
                .iter()
                .map(|pt| Circle::new(scaled(pt), 4, col.filled())),
        )?;
    }
    // f(x) only where it was fitted (an exp-polynomial diverges outside), and only where it lies
    // inside the axes: each stretch inside is its own line, so that a dip below the axis is a
    // gap, not a line drawn along the bottom.
    let (f0, f1) = f_range.map_or((xr.start, xr.end), |(a, b)| {
        (a.max(xr.start), b.min(xr.end))
    });
    let curve: Vec<(f64, f64)> = (0..=300)
        .map(|k| f0 + (f1 - f0) * k as f64 / 300.0)
        .map(|x| (x, p.f(q, x)))
        .collect();
    let stretches = stretches_inside(&curve, &yr);
    for stretch in &stretches {
        chart.draw_series(LineSeries::new(stretch.clone(), BLACK.stroke_width(2)))?;
    }
    chart.draw_series(DashedLineSeries::new(
        vec![(0.0, yr.start), (0.0, yr.end)],
        6,
        6,
        PHI_C_GREEN.stroke_width(2),
    ))?;
    // Inset: the unscaled flow curves, 𝒫 against γ̇* per φ, in the corner of the axes that
    // covers the fewest data points and points of f(x).
    let covered: Vec<(i32, i32)> = all
        .iter()
        .chain(stretches.iter().flatten())
        .map(|v| chart.backend_coord(v))
        .collect();
    let inset = inset_area(area, chart.plotting_area().get_pixel_range(), &covered);
    inset.fill(&WHITE)?;
    let phis = distinct(c.points.iter().map(|p| p.phi));
    let gr = log_range(c.points.iter().map(|p| p.gdot_star));
    let vr = log_range(c.points.iter().map(raw));
    let (gt, vt) = (LogTicks::new(&gr), LogTicks::new(&vr));
    let v_floor = vr.start;
    let mut ic = ChartBuilder::on(&inset)
        .caption("unscaled; colour φ: low green → high magenta", (FONT, 14))
        .margin(4)
        .x_label_area_size(40)
        .y_label_area_size(56)
        .build_cartesian_2d(log_axis(gr), log_axis(vr))?;
    ic.configure_mesh()
        .label_style((FONT, 13))
        .x_label_formatter(&|v| gt.label(*v))
        .y_label_formatter(&|v| vt.label(*v))
        .x_labels(4)
        .y_labels(4)
        .light_line_style(WHITE)
        .draw()?;
    axis_titles(&inset, ic.plotting_area(), ("γ̇*", name), 15.0, (30, 44))?;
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
        ic.draw_series(
            c.points
                .iter()
                .filter(|p| (p.phi - phi).abs() <= 1e-12)
                .filter_map(|p| y_bar((p.gdot_star, raw(p)), raw_sem(p), v_floor, col)),
        )?;
    }
    Ok(())
}

/// The inset's area: 42 % of the axes' width and 48 % of their height, in whichever corner of
/// the axes (absolute pixel ranges `px`, `py`) holds the fewest of `covered` (absolute pixel
/// positions of what is drawn there); ties go to the lower right, then the upper left, upper
/// right, lower left.
fn inset_area<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    (px, py): (std::ops::Range<i32>, std::ops::Range<i32>),
    covered: &[(i32, i32)],
) -> DrawingArea<DB, Shift> {
    let (w, h) = area.dim_in_pixel();
    let (w, h) = (w as i32, h as i32);
    let (base_x, base_y) = area.get_base_pixel();
    // The axes' edges relative to `area`, kept a few pixels clear of the frame.
    let (left, right) = (px.start - base_x + 4, px.end - base_x - 4);
    let (top, bottom) = (py.start - base_y + 4, py.end - base_y - 4);
    let iw = (right - left) * 42 / 100;
    let ih = (bottom - top) * 48 / 100;
    // (x0, y0) of each corner's box, relative to `area`, in the order of preference.
    let corners = [
        (right - iw, bottom - ih),
        (left, top),
        (right - iw, top),
        (left, bottom - ih),
    ];
    let count = |&(x0, y0): &(i32, i32)| {
        covered
            .iter()
            .filter(|&&(x, y)| {
                let (x, y) = (x - base_x, y - base_y);
                x >= x0 && x <= x0 + iw && y >= y0 && y <= y0 + ih
            })
            .count()
    };
    let (x0, y0) = corners
        .iter()
        .enumerate()
        .min_by_key(|(k, c)| (count(c), *k))
        .map(|(_, c)| *c)
        .expect("four corners");
    area.margin(y0, h - y0 - ih, x0, w - x0 - iw)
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
    let (main, side) = with_legend_strip(&root);
    let panels = main.split_evenly((1, 2));
    collapse_panel(
        &panels[0],
        c,
        p,
        f_range,
        Quantity::P,
        corrected,
        "(a) pressure",
    )?;
    collapse_panel(
        &panels[1],
        c,
        p,
        f_range,
        Quantity::Tau,
        corrected,
        "(b) shear stress",
    )?;
    let mut entries = rate_entries(&by_rate(c));
    entries.push((Mark::Line(BLACK), "fitted f(x)".into()));
    entries.push((Mark::Dashed(PHI_C_GREEN), "x = 0 (φ = φ_{c})".into()));
    let y = legend(&side, (6, 60), Some("data ± 1 SEM"), &entries, 16.0)?;
    let fit = [
        (Mark::Blank, format!("φ_{{c}} = {:.4}", p.phi_c)),
        (Mark::Blank, format!("y/zν = {:.3}", p.y_over_znu)),
        (Mark::Blank, format!("1/zν = {:.3}", p.one_over_znu)),
    ];
    legend(&side, (6, y + 12), Some("fit"), &fit, 16.0)?;
    Ok(())
}

/// Figs. 3 and 4: the scaling collapse of p* and τ* with their SEMs, without (default) or with
/// the fitted corrections removed, the fitted f(x) over `f_range` (the x range it was fitted
/// on), and an inset of the unscaled flow curves.
pub fn collapse(
    c: &FlowCurves,
    p: &ScalingParams,
    (f_range, corrected): (Option<(f64, f64)>, bool),
    title: &str,
    out: &Path,
    fig: &FigureOptions,
) -> Result<Vec<PathBuf>> {
    Ok(render!(
        out,
        (1900, 780),
        fig,
        draw_collapse(c, p, f_range, corrected, title)
    )?)
}

fn draw_scan<DB: DrawingBackend>(root: &DrawingArea<DB, Shift>, rows: &[ScanRow]) -> DrawResult<()>
where
    DB::ErrorType: 'static,
{
    let (main, side) = with_legend_strip(root);
    let panels = main.split_evenly((1, 2));
    let xr = log_range(rows.iter().map(|r| r.gdot_max));
    let xt = LogTicks::new(&xr);
    let yr = lin_range(rows.iter().map(|r| r.chi2_dof).chain([0.0, 1.0]));
    let mut chart = ChartBuilder::on(&panels[0])
        .caption("(a) goodness of fit", (FONT, 24))
        .margin(15)
        .x_label_area_size(60)
        .y_label_area_size(85)
        .build_cartesian_2d(log_axis(xr.clone()), yr)?;
    chart
        .configure_mesh()
        .label_style((FONT, 18))
        .x_label_formatter(&|v| xt.label(*v))
        .y_label_formatter(&|v| format!("{v:.2}"))
        .light_line_style(WHITE)
        .draw()?;
    axis_titles(
        &panels[0],
        chart.plotting_area(),
        ("γ̇*_{max}", "χ²/DOF"),
        22.0,
        (45, 70),
    )?;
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
        .caption("(b) exponents", (FONT, 24))
        .margin(15)
        .x_label_area_size(60)
        .y_label_area_size(85)
        .build_cartesian_2d(log_axis(xr), yr2)?;
    chart
        .configure_mesh()
        .light_line_style(WHITE)
        .label_style((FONT, 18))
        .x_label_formatter(&|v| xt.label(*v))
        .draw()?;
    axis_titles(
        &panels[1],
        chart.plotting_area(),
        ("γ̇*_{max}", "exponent"),
        22.0,
        (45, 70),
    )?;
    let series = [(1, "y/zν", RED), (2, "1/zν", BLUE), (3, "ω/z", PHI_C_GREEN)];
    for (k, _, col) in series {
        let pts: Vec<(f64, f64)> = rows.iter().map(|r| (r.gdot_max, r.values[k])).collect();
        chart.draw_series(LineSeries::new(pts.clone(), col.stroke_width(2)))?;
        chart.draw_series(pts.iter().map(|&v| Circle::new(v, 5, col.filled())))?;
    }
    let mut entries = vec![
        (Mark::Dot(BLACK), "χ²/DOF".to_string()),
        (Mark::Dashed(PHI_C_GREEN), "χ²/DOF = 1".to_string()),
    ];
    entries.extend(
        series
            .iter()
            .map(|&(_, n, c)| (Mark::Dot(c), n.to_string())),
    );
    let y = legend(&side, (6, 60), None, &entries, 16.0)?;
    let notes = [
        (Mark::Blank, "each point: one fit".to_string()),
        (Mark::Blank, "without jackknife".to_string()),
        (Mark::Blank, "(no error bars)".to_string()),
    ];
    legend(&side, (6, y + 12), None, &notes, 16.0)?;
    Ok(())
}

/// χ²/DOF and the exponents of the critical-scaling fit against γ̇*_max.
pub fn scan(rows: &[ScanRow], out: &Path, fig: &FigureOptions) -> Result<Vec<PathBuf>> {
    if rows.is_empty() {
        return Err(AnalysisError::Degenerate("scan plot: no rows".into()));
    }
    Ok(render!(out, (1800, 700), fig, draw_scan(rows))?)
}

/// A linear axis's tick label: up to four decimals, trailing zeros dropped, a true minus sign,
/// and a zero that rounding left negative printed as 0.
fn linear_label(v: f64) -> String {
    let s = format!("{v:.4}");
    let s = s.trim_end_matches('0').trim_end_matches('.');
    match s {
        "-0" | "" => "0".into(),
        s => s.replace('-', "−"),
    }
}

#[cfg(test)]
mod linear_label_tests {
    #[test]
    fn no_negative_zero() {
        assert_eq!(super::linear_label(-1e-17), "0");
        assert_eq!(super::linear_label(-0.2), "−0.2");
        assert_eq!(super::linear_label(0.4), "0.4");
        assert_eq!(super::linear_label(0.05), "0.05");
        assert_eq!(super::linear_label(2.0), "2");
    }
}

#[cfg(test)]
mod inset_tests {
    use super::*;

    /// The inset leaves the lower right (its first choice) when data lie there, and takes the
    /// upper left, the next choice, when both lower corners are full.
    #[test]
    fn the_inset_goes_where_nothing_is_drawn() {
        let mut buf = vec![0u8; 400 * 300 * 3];
        let area = BitMapBackend::with_buffer(&mut buf, (400, 300)).into_drawing_area();
        let axes = (100..380, 20..260);
        let empty = inset_area(&area, axes.clone(), &[]);
        assert_eq!(
            empty.get_base_pixel(),
            (380 - 4 - 272 * 42 / 100, 260 - 4 - 232 * 48 / 100)
        );
        let lower = [(370, 250), (110, 250), (360, 240)];
        let moved = inset_area(&area, axes.clone(), &lower);
        assert_eq!(moved.get_base_pixel(), (104, 24));
        let dims = moved.dim_in_pixel();
        assert_eq!(dims, (272 * 42 / 100, 232 * 48 / 100));
    }
}
