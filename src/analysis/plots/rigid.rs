//! Figs. 1 and 2: the viscosities and the friction coefficient against φ per γ̇*, with the
//! rigid-suspension models and the φc line.

use super::*;

/// One panel of a per-rate quantity against φ, log y, with the two models and the φc line.
fn phi_panel<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    c: &FlowCurves,
    phi_c: f64,
    (caption, y_desc): (&str, &str),
    get: impl Fn(&FlowPoint) -> f64,
    model: impl Fn(&dyn RigidModel, f64) -> Option<f64> + Copy,
    legend: Option<SeriesLabelPosition>,
) -> DrawResult<()>
where
    DB::ErrorType: 'static,
{
    let groups = by_rate(c);
    let xr = lin_range(c.points.iter().map(|p| p.phi));
    let yr = log_range(c.points.iter().map(&get));
    let mut chart = ChartBuilder::on(area)
        .caption(caption, (FONT, 26))
        .margin(15)
        .x_label_area_size(55)
        .y_label_area_size(85)
        .build_cartesian_2d(xr.clone(), yr.clone().log_scale())?;
    chart
        .configure_mesh()
        .x_desc("φ")
        .y_desc(y_desc)
        .label_style((FONT, 18))
        .axis_desc_style((FONT, 24))
        .y_label_formatter(&|v| sci(*v))
        .x_label_formatter(&|v| format!("{v:.2}"))
        .light_line_style(WHITE)
        .draw()?;
    let n = groups.len();
    for (k, (g, pts)) in groups.iter().enumerate() {
        let col = rate_color(k, n);
        let line: Vec<(f64, f64)> = pts.iter().map(|p| (p.phi, get(p))).collect();
        chart
            .draw_series(LineSeries::new(line.clone(), col.stroke_width(2)))?
            .label(rate_label(*g))
            .legend(move |(x, y)| Circle::new((x + 10, y), 5, col.filled()));
        chart.draw_series(
            line.iter()
                .map(|&(x, y)| Circle::new((x, y), 4, col.filled())),
        )?;
    }
    let bgp = Bgp2011::new(phi_c);
    let che = Chevremont2019::new(phi_c);
    let in_range = |v: &(f64, f64)| v.1 > yr.start && v.1 < yr.end;
    let cc: Vec<_> = model_curve(&che, xr.start, model)
        .into_iter()
        .filter(in_range)
        .collect();
    chart
        .draw_series(LineSeries::new(cc, BLACK.stroke_width(3)))?
        .label(che.label())
        .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 22, y)], BLACK.stroke_width(3)));
    let cb: Vec<_> = model_curve(&bgp, xr.start, model)
        .into_iter()
        .filter(in_range)
        .collect();
    chart
        .draw_series(DashedLineSeries::new(cb, 10, 6, MODEL_BLUE.stroke_width(3)))?
        .label(bgp.label())
        .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 22, y)], MODEL_BLUE.stroke_width(3)));
    chart
        .draw_series(LineSeries::new(
            vec![(phi_c, yr.start), (phi_c, yr.end)],
            PHI_C_GREEN.stroke_width(3),
        ))?
        .label(format!("φc = {phi_c}"))
        .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 22, y)], PHI_C_GREEN.stroke_width(3)));
    if let Some(pos) = legend {
        chart
            .configure_series_labels()
            .position(pos)
            .background_style(WHITE.mix(0.85))
            .border_style(BLACK)
            .label_font((FONT, 16))
            .draw()?;
    }
    Ok(())
}

fn draw_viscosity<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    c: &FlowCurves,
    phi_c: f64,
) -> DrawResult<()>
where
    DB::ErrorType: 'static,
{
    let panels = root.split_evenly((1, 2));
    phi_panel(
        &panels[0],
        c,
        phi_c,
        ("(a) shear viscosity", "η_τ"),
        |p| p.eta_tau,
        |m, x| m.eta_tau(x),
        Some(SeriesLabelPosition::UpperLeft),
    )?;
    phi_panel(
        &panels[1],
        c,
        phi_c,
        ("(b) normal viscosity", "η_p"),
        |p| p.eta_p,
        |m, x| m.eta_p(x),
        None,
    )?;
    Ok(())
}

fn draw_friction<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    c: &FlowCurves,
    phi_c: f64,
) -> DrawResult<()>
where
    DB::ErrorType: 'static,
{
    phi_panel(
        root,
        c,
        phi_c,
        ("friction coefficient", "μ = η_τ/η_p"),
        |p| p.mu,
        |m, x| m.mu(x),
        Some(SeriesLabelPosition::LowerLeft),
    )
}

/// Fig. 1: η_τ and η_p against φ per γ̇*, with the Boyer 2011 (dashed blue) and Chèvremont
/// 2019 (solid black) models and the φc line.
pub fn viscosity(c: &FlowCurves, phi_c: f64, out: &Path) -> Result<Vec<PathBuf>> {
    Ok(render!(out, (1700, 750), draw_viscosity(c, phi_c))?)
}

/// Fig. 2: μ against φ per γ̇*, with the models.
pub fn friction(c: &FlowCurves, phi_c: f64, out: &Path) -> Result<Vec<PathBuf>> {
    Ok(render!(out, (1000, 780), draw_friction(c, phi_c))?)
}
