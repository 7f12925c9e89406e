//! The engine-stability figure: per method the largest stable dt/t_rot over the state points,
//! with the constraint that binds there.

use super::*;

fn binding_marker<DB: DrawingBackend>(
    chart: &mut ChartContext<
        '_,
        DB,
        Cartesian2d<
            plotters::coord::types::RangedCoordf64,
            plotters::coord::combinators::LogCoord<f64>,
        >,
    >,
    pt: (f64, f64),
    b: Binding,
    col: RGBColor,
) -> DrawResult<()>
where
    DB::ErrorType: 'static,
{
    let s = 9;
    let st = col.filled();
    match b {
        Binding::RollTwist => {
            chart.draw_series(std::iter::once(
                EmptyElement::at(pt) + Circle::new((0, 0), s, st),
            ))?;
        }
        Binding::Tangential => {
            chart.draw_series(std::iter::once(
                EmptyElement::at(pt) + Rectangle::new([(-s, -s), (s, s)], st),
            ))?;
        }
        Binding::Normal => {
            chart.draw_series(std::iter::once(
                EmptyElement::at(pt) + Polygon::new(vec![(0, -s - 2), (-s, s), (s, s)], st),
            ))?;
        }
        Binding::Unknown => {
            chart.draw_series(std::iter::once(
                EmptyElement::at(pt) + Circle::new((0, 0), s, col.stroke_width(2)),
            ))?;
        }
    }
    Ok(())
}

pub(super) fn draw<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    points: &[StabilityPoint],
    methods: &[EngineMethod],
    stokes: &[f64],
    opts: &EngineStabilityOptions,
) -> DrawResult<()>
where
    DB::ErrorType: 'static,
{
    let n = points.first().map_or(opts.n, |_| opts.n);
    // Two lines: one would be wider than the figure and be clipped.
    let title = format!(
        "Engine stability: largest dt/t_rot surviving {} steps, N = {n}",
        opts.steps
    );
    let root = root.titled(&title, (FONT, 26))?.titled(
        "bar: up to the smallest unstable dt; dashed: t_contact/t_rot",
        (FONT, 20),
    )?;
    let (w, _) = root.dim_in_pixel();
    let (main, side) = root.split_horizontally(w - 320);
    let panels = main.split_evenly((methods.len().max(1), stokes.len().max(1)));
    let mut gdots: Vec<f64> = points.iter().map(|p| p.gdot).collect();
    gdots.sort_by(f64::total_cmp);
    gdots.dedup();
    let mut phis: Vec<f64> = points.iter().map(|p| p.phi).collect();
    phis.sort_by(f64::total_cmp);
    phis.dedup();
    let ys: Vec<f64> = points
        .iter()
        .flat_map(|p| {
            let s = &p.prepared.scales;
            [p.lo, p.hi, Some(s.t_contact / s.t_rot)]
        })
        .flatten()
        .filter(|y| y.is_finite() && *y > 0.0)
        .collect();
    let (yl, yh) = ys
        .iter()
        .fold((opts.start, opts.start), |(a, b), &y| (a.min(y), b.max(y)));
    let y_range = yl / 1.6..yh * 1.6;
    let yt = LogTicks::new(&y_range);
    let (pl, ph) = (phis[0], phis[phis.len() - 1]);
    let pad = ((ph - pl) * 0.12).max(0.02);
    let x_range = pl - pad..ph + pad;
    for (r, m) in methods.iter().enumerate() {
        for (c, &st) in stokes.iter().enumerate() {
            let area = &panels[r * stokes.len() + c];
            let mut chart = ChartBuilder::on(area)
                .caption(
                    format!("{}, St = {}", m.label(), crate::figure::sci_sup(st)),
                    (FONT, 22),
                )
                .margin(14)
                .x_label_area_size(52)
                .y_label_area_size(80)
                .build_cartesian_2d(x_range.clone(), y_range.clone().log_scale())?;
            chart
                .configure_mesh()
                .x_desc("φ")
                .y_desc("largest stable dt / t_rot")
                .label_style((FONT, 18))
                .axis_desc_style((FONT, 20))
                .x_labels(phis.len().max(2) + 1)
                .x_label_formatter(&|v| format!("{v:.2}"))
                .y_label_formatter(&|v| yt.label(*v))
                .light_line_style(WHITE)
                .bold_line_style(RGBColor(225, 225, 225))
                .draw()?;
            for (k, &g) in gdots.iter().enumerate() {
                let col = method_color(k);
                let mine: Vec<&StabilityPoint> = points
                    .iter()
                    .filter(|p| p.method == *m && p.stokes == st && p.gdot == g)
                    .collect();
                if mine.is_empty() {
                    continue;
                }
                // t_contact / t_rot depends on density and the smallest radius only.
                let tc = mine[0].prepared.scales.t_contact / mine[0].prepared.scales.t_rot;
                chart.draw_series(DashedLineSeries::new(
                    vec![(x_range.start, tc), (x_range.end, tc)],
                    10,
                    6,
                    col.stroke_width(2),
                ))?;
                // Offset the curves a little in φ so that bars do not overlap.
                let dx = (k as f64 - (gdots.len() as f64 - 1.0) / 2.0) * 0.006;
                let line: Vec<(f64, f64)> = mine
                    .iter()
                    .filter_map(|p| p.lo.map(|y| (p.phi + dx, y)))
                    .collect();
                chart.draw_series(LineSeries::new(line, col.stroke_width(2)))?;
                for p in &mine {
                    let x = p.phi + dx;
                    if let (Some(l), Some(h)) = (p.lo, p.hi) {
                        chart.draw_series(std::iter::once(PathElement::new(
                            vec![(x, l), (x, h)],
                            col.stroke_width(3),
                        )))?;
                        chart.draw_series(std::iter::once(
                            EmptyElement::at((x, h))
                                + PathElement::new(vec![(-6, 0), (6, 0)], col.stroke_width(3)),
                        ))?;
                    }
                    match p.lo {
                        Some(l) => binding_marker(&mut chart, (x, l), p.binding, col)?,
                        None => {
                            chart.draw_series(std::iter::once(
                                EmptyElement::at((x, y_range.start))
                                    + PathElement::new(
                                        vec![(-8, -3), (8, -19)],
                                        col.stroke_width(3),
                                    )
                                    + PathElement::new(
                                        vec![(-8, -19), (8, -3)],
                                        col.stroke_width(3),
                                    ),
                            ))?;
                        }
                    }
                }
            }
        }
    }
    let mut y = 30;
    crate::figure::draw_rich(
        &side,
        "colour: γ̇*",
        (10, y + 10),
        20.0,
        (false, false),
        BLACK,
    )?;
    y += 32;
    for (k, &g) in gdots.iter().enumerate() {
        let c = method_color(k);
        side.draw(&PathElement::new(
            vec![(10, y + 9), (50, y + 9)],
            c.stroke_width(3),
        ))?;
        crate::figure::draw_rich(
            &side,
            &format!("γ̇* = {}", crate::figure::sci_sup(g)),
            (58, y + 9),
            18.0,
            (false, false),
            BLACK,
        )?;
        y += 30;
    }
    y += 16;
    side.draw(&Text::new(
        "marker: binding constraint",
        (10, y),
        (FONT, 20),
    ))?;
    y += 34;
    let gray = RGBColor(60, 60, 60);
    for (b, label) in [
        (Binding::RollTwist, "roll/twist lubrication"),
        (Binding::Tangential, "tangential lubrication"),
        (Binding::Normal, "normal (contact stiffness)"),
        (Binding::Unknown, "not diagnosed"),
    ] {
        let (cx, cy, s) = (26, y + 9, 9);
        match b {
            Binding::RollTwist => side.draw(&Circle::new((cx, cy), s, gray.filled()))?,
            Binding::Tangential => side.draw(&Rectangle::new(
                [(cx - s, cy - s), (cx + s, cy + s)],
                gray.filled(),
            ))?,
            Binding::Normal => side.draw(&Polygon::new(
                vec![(cx, cy - s - 2), (cx - s, cy + s), (cx + s, cy + s)],
                gray.filled(),
            ))?,
            Binding::Unknown => side.draw(&Circle::new((cx, cy), s, gray.stroke_width(2)))?,
        }
        side.draw(&Text::new(label, (46, y), (FONT, 18)))?;
        y += 30;
    }
    y += 16;
    for line in [
        "binding: at 1.5 x the smallest",
        "unstable dt, stable without",
        "roll/twist lubrication (●),",
        "only without tangential too",
        "(■), or neither (▲)",
        "",
        "× on the bottom edge:",
        "unstable at the range's",
        "smallest dt",
    ] {
        side.draw(&Text::new(line, (10, y), (FONT, 17)))?;
        y += 22;
    }
    Ok(())
}
