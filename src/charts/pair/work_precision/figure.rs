//! The work-precision figures: error against cost and against dt per motion, one marker per
//! resolution and one line style per θ.

use super::*;

fn res_color(r: Resolution) -> RGBColor {
    match r {
        Resolution::Exact => RGBColor(31, 119, 180),
        Resolution::NewtonRaphson => RGBColor(255, 127, 14),
        Resolution::Dichotomy => RGBColor(44, 160, 44),
        Resolution::ExactAdim => RGBColor(214, 39, 40),
    }
}

/// Marker radius: large for resolution 0, shrinking, so that coinciding curves stay visible.
fn marker_size(r: Resolution) -> i32 {
    match r {
        Resolution::Exact => 9,
        Resolution::NewtonRaphson => 7,
        Resolution::Dichotomy => 5,
        Resolution::ExactAdim => 3,
    }
}

fn theta_index(theta: f64) -> usize {
    THETAS.iter().position(|&t| t == theta).unwrap_or(0)
}

/// A marker of θ's shape (circle 0.5, triangle 0.55, square 1) at a point.
fn marker<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    (x, y): (i32, i32),
    theta: f64,
    size: i32,
    style: ShapeStyle,
) -> DrawResult<()>
where
    DB::ErrorType: 'static,
{
    match theta_index(theta) {
        0 => area.draw(&Circle::new((x, y), size, style))?,
        1 => area.draw(&PathElement::new(
            vec![
                (x, y - size),
                (x - size, y + size),
                (x + size, y + size),
                (x, y - size),
            ],
            style,
        ))?,
        _ => area.draw(&Rectangle::new(
            [(x - size, y - size), (x + size, y + size)],
            style,
        ))?,
    }
    Ok(())
}

fn line_style(theta: f64) -> (u32, u32) {
    // (dash, gap) in pixels; solid for θ = 0.5.
    match theta_index(theta) {
        0 => (1000, 0),
        1 => (12, 6),
        _ => (3, 5),
    }
}

/// Errors below this are drawn at it.
const FLOOR: f64 = 1e-16;

/// One panel: error against `x` (cost or dt) per method, with order-1 and order-2 guides.
fn panel<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    pts: &[&WpPoint],
    (x_of, x_desc): (&dyn Fn(&WpPoint) -> f64, &str),
    caption: &str,
    increasing: bool,
    methods: &[Method],
) -> DrawResult<()>
where
    DB::ErrorType: 'static,
{
    let xs: Vec<f64> = pts.iter().map(|p| x_of(p)).filter(|x| *x > 0.0).collect();
    let errs: Vec<f64> = pts
        .iter()
        .map(|p| p.error)
        .filter(|e| e.is_finite())
        .map(|e| e.max(FLOOR))
        .collect();
    if xs.is_empty() || errs.is_empty() {
        return Ok(());
    }
    let (xl, xh) = xs
        .iter()
        .fold((f64::INFINITY, 0.0f64), |(a, b), &x| (a.min(x), b.max(x)));
    let (el, eh) = errs
        .iter()
        .fold((f64::INFINITY, 0.0f64), |(a, b), &e| (a.min(e), b.max(e)));
    let x_range = xl / 1.6..xh * 1.6;
    let y_top = (eh * 3.0).max(2.0);
    let y_range = el / 3.0..y_top;
    let mut chart = ChartBuilder::on(area)
        .caption(caption, (FONT, 24))
        .margin(14)
        .x_label_area_size(58)
        .y_label_area_size(86)
        .build_cartesian_2d(x_range.clone().log_scale(), y_range.clone().log_scale())?;
    let (xt, yt) = (LogTicks::new(&x_range), LogTicks::new(&y_range));
    chart
        .configure_mesh()
        .x_desc(x_desc)
        .y_desc("error (relative to the largest reference value)")
        .label_style((FONT, 18))
        .axis_desc_style((FONT, 20))
        .x_label_formatter(&|v| xt.label(*v))
        .y_label_formatter(&|v| yt.label(*v))
        .light_line_style(WHITE)
        .bold_line_style(RGBColor(225, 225, 225))
        .draw()?;
    // Slope guides from the corner of the smallest errors.
    let (x_a, y_a) = if increasing { (xl, el) } else { (xh, el) };
    for (order, label) in [(1.0, "order 1"), (2.0, "order 2")] {
        let s: f64 = if increasing { order } else { -order };
        // Extend until the guide leaves the y range or the x range.
        let x_end = if increasing {
            (x_a * (y_range.end / y_a).powf(1.0 / s)).min(xh)
        } else {
            (x_a * (y_range.end / y_a).powf(1.0 / s)).max(xl)
        };
        let line: Vec<(f64, f64)> = (0..=50)
            .map(|k| x_a * (x_end / x_a).powf(k as f64 / 50.0))
            .map(|x| (x, y_a * (x / x_a).powf(s)))
            .collect();
        let end = *line.last().expect("51 points");
        chart.draw_series(DashedLineSeries::new(
            line,
            8,
            6,
            RGBColor(110, 110, 110).stroke_width(2),
        ))?;
        chart.draw_series(std::iter::once(Text::new(
            label,
            end,
            (FONT, 17).into_font().color(&RGBColor(90, 90, 90)),
        )))?;
    }
    for m in methods {
        let mut mine: Vec<&&WpPoint> = pts.iter().filter(|p| p.method == *m).collect();
        mine.sort_by(|a, b| x_of(a).total_cmp(&x_of(b)));
        let col = res_color(m.resolution);
        let line: Vec<(f64, f64)> = mine
            .iter()
            .filter(|p| p.error.is_finite() && x_of(p) > 0.0)
            .map(|p| (x_of(p), p.error.max(FLOOR)))
            .collect();
        let (dash, gap) = line_style(m.theta);
        if gap == 0 {
            chart.draw_series(LineSeries::new(line.clone(), col.stroke_width(2)))?;
        } else {
            chart.draw_series(DashedLineSeries::new(
                line.clone(),
                dash,
                gap,
                col.stroke_width(2),
            ))?;
        }
        let size = marker_size(m.resolution);
        let style = if size >= 7 {
            col.stroke_width(2)
        } else {
            col.filled()
        };
        for &pt in &line {
            match theta_index(m.theta) {
                0 => chart.draw_series(std::iter::once(
                    EmptyElement::at(pt) + Circle::new((0, 0), size, style),
                ))?,
                1 if style.filled => chart.draw_series(std::iter::once(
                    EmptyElement::at(pt)
                        + Polygon::new(vec![(0, -size), (-size, size), (size, size)], style),
                ))?,
                1 => chart.draw_series(std::iter::once(
                    EmptyElement::at(pt)
                        + PathElement::new(
                            vec![(0, -size), (-size, size), (size, size), (0, -size)],
                            style,
                        ),
                ))?,
                _ => chart.draw_series(std::iter::once(
                    EmptyElement::at(pt) + Rectangle::new([(-size, -size), (size, size)], style),
                ))?,
            };
        }
        // Failed runs: a cross on the top edge.
        for p in mine.iter().filter(|p| !p.error.is_finite()) {
            let c = col.stroke_width(3);
            chart.draw_series(std::iter::once(
                EmptyElement::at((x_of(p), y_range.end))
                    + PathElement::new(vec![(-7, 2), (7, 16)], c)
                    + PathElement::new(vec![(-7, 16), (7, 2)], c),
            ))?;
        }
    }
    Ok(())
}

/// The legend of resolutions (colours) and θ (markers and lines).
fn legend<DB: DrawingBackend>(area: &DrawingArea<DB, Shift>, stiff: bool) -> DrawResult<()>
where
    DB::ErrorType: 'static,
{
    let mut y = 30;
    let text = |s: &str| (s.to_string(), (FONT, 19));
    if !stiff {
        area.draw(&Text::new("colour: resolution", (10, y), (FONT, 19)))?;
        y += 30;
        for r in 0..4 {
            let res = Resolution::from_index(r).expect("0..4");
            let c = res_color(res);
            area.draw(&Rectangle::new([(14, y), (40, y + 18)], c.filled()))?;
            let (s, f) = text(&format!("res {r}"));
            area.draw(&Text::new(s, (50, y), f))?;
            y += 28;
        }
        y += 12;
    }
    area.draw(&Text::new("marker, line: θ", (10, y), (FONT, 19)))?;
    y += 34;
    for theta in THETAS {
        let (dash, gap) = line_style(theta);
        let st = BLACK.stroke_width(2);
        if gap == 0 {
            area.draw(&PathElement::new(vec![(10, y), (70, y)], st))?;
        } else {
            let mut x = 10;
            while x < 70 {
                area.draw(&PathElement::new(
                    vec![(x, y), ((x + dash as i32).min(70), y)],
                    st,
                ))?;
                x += (dash + gap) as i32;
            }
        }
        marker(area, (40, y), theta, 7, BLACK.stroke_width(2))?;
        let (s, f) = text(&format!("θ = {theta}"));
        area.draw(&Text::new(s, (80, y - 10), f))?;
        y += 34;
    }
    y += 10;
    let notes: &[&str] = if stiff {
        &["× on the top edge:", "the run failed."]
    } else {
        &[
            "Markers shrink from",
            "res 0 to res 3 so that",
            "coinciding curves",
            "stay visible.",
            "",
            "× on the top edge:",
            "the run failed.",
        ]
    };
    for &line in notes {
        area.draw(&Text::new(line, (10, y), (FONT, 16)))?;
        y += 22;
    }
    Ok(())
}

pub(super) fn draw_motion<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    pts: &[&WpPoint],
    title: &str,
    timed: bool,
) -> DrawResult<()>
where
    DB::ErrorType: 'static,
{
    let root = root.titled(title, (FONT, 26))?;
    let (w, _) = root.dim_in_pixel();
    let (main, side) = root.split_horizontally(w - 210);
    let panels = main.split_evenly((1, 2));
    let methods = all_methods();
    if timed {
        panel(
            &panels[0],
            pts,
            (&|p| p.wall_s, "cost: wall time of one run [s]"),
            "(a) work-precision",
            false,
            &methods,
        )?;
    } else {
        panel(
            &panels[0],
            pts,
            (&|p| p.steps as f64, "cost: number of steps"),
            "(a) work-precision (untimed)",
            false,
            &methods,
        )?;
    }
    panel(
        &panels[1],
        pts,
        (&|p| p.dt_over_tvisc, "dt / t_visc"),
        "(b) convergence",
        true,
        &methods,
    )?;
    legend(&side, false)
}

pub(super) fn draw_stiff<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    pts: &[&WpPoint],
    motions: &[&Motion],
) -> DrawResult<()>
where
    DB::ErrorType: 'static,
{
    let root = root.titled(
        "Resolution 0 with the paper's keps = 5e4 (its own reference): error against dt",
        (FONT, 26),
    )?;
    let (w, _) = root.dim_in_pixel();
    let (main, side) = root.split_horizontally(w - 210);
    let n = motions.len().max(1);
    let cols = n.div_ceil(2);
    let panels = main.split_evenly((2, cols));
    let methods = stiff_methods();
    for (k, m) in motions.iter().enumerate() {
        let mine: Vec<&WpPoint> = pts.iter().copied().filter(|p| p.motion == m.name).collect();
        panel(
            &panels[k],
            &mine,
            (&|p| p.dt_over_tvisc, "dt / t_visc"),
            &m.name,
            true,
            &methods,
        )?;
    }
    legend(&side, true)
}
