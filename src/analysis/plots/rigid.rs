//! Figs. 1 and 2: the viscosities and the friction coefficient against φ per γ̇*, with the
//! rigid-suspension model of Boyer et al. (2011) and the φc line.

use super::*;

/// A per-rate quantity and its SEM at a state point.
type Getter = fn(&FlowPoint) -> (f64, f64);

/// A rigid-suspension model's value at φ, `None` where it has none.
type ModelOf = fn(&dyn RigidModel, f64) -> Option<f64>;

/// What the rigid-suspension panels draw beside the data.
#[derive(Debug, Clone, Copy)]
struct Models<'a> {
    /// The jamming point of the models and of the vertical line.
    phi_c: f64,
    /// Where that φc comes from, said in the legend (empty: not said).
    phi_c_source: &'a str,
    /// Also the Chèvremont-type form, whose constants are this crate's unverified reading.
    chevremont: bool,
}

/// The Chèvremont-type curve's legend, two rows: what it is, not a citation.
const CHEVREMONT_LABEL: [&str; 2] = ["Chèvremont-type form", "(constants unverified)"];

/// One panel of a per-rate quantity against φ, log y, with its error bars, the models and the
/// φc line.
fn phi_panel<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    c: &FlowCurves,
    models: Models,
    (caption, y_desc): (&str, &str),
    get: Getter,
    model: ModelOf,
) -> DrawResult<()>
where
    DB::ErrorType: 'static,
{
    let phi_c = models.phi_c;
    let groups = by_rate(c);
    let xr = lin_range(c.points.iter().map(|p| p.phi));
    let yr = log_range(c.points.iter().map(|p| get(p).0));
    let ticks = LogTicks::new(&yr);
    let mut chart = ChartBuilder::on(area)
        .caption(caption, (FONT, 26))
        .margin(15)
        .x_label_area_size(60)
        .y_label_area_size(95)
        .build_cartesian_2d(xr.clone(), log_axis(yr.clone()))?;
    chart
        .configure_mesh()
        .label_style((FONT, 18))
        .y_label_formatter(&|v| ticks.label(*v))
        .x_label_formatter(&|v| format!("{v:.2}"))
        .light_line_style(WHITE)
        .draw()?;
    axis_titles(area, chart.plotting_area(), ("φ", y_desc), 24.0, (45, 78))?;
    let n = groups.len();
    for (k, (_, pts)) in groups.iter().enumerate() {
        let col = rate_color(k, n);
        let line: Vec<(f64, f64)> = pts.iter().map(|p| (p.phi, get(p).0)).collect();
        chart.draw_series(LineSeries::new(line.clone(), col.stroke_width(2)))?;
        chart.draw_series(
            pts.iter()
                .filter_map(|p| y_bar((p.phi, get(p).0), get(p).1, yr.start, col)),
        )?;
        chart.draw_series(
            line.iter()
                .map(|&(x, y)| Circle::new((x, y), 4, col.filled())),
        )?;
    }
    if models.chevremont {
        let che = Chevremont2019::new(phi_c);
        for cc in stretches_inside(&model_curve(&che, xr.start, model), &yr) {
            chart.draw_series(LineSeries::new(cc, BLACK.stroke_width(3)))?;
        }
    }
    let bgp = Bgp2011::new(phi_c);
    for cb in stretches_inside(&model_curve(&bgp, xr.start, model), &yr) {
        chart.draw_series(DashedLineSeries::new(cb, 10, 6, MODEL_BLUE.stroke_width(3)))?;
    }
    chart.draw_series(LineSeries::new(
        vec![(phi_c, yr.start), (phi_c, yr.end)],
        PHI_C_GREEN.stroke_width(3),
    ))?;
    Ok(())
}

/// The legend strip of Figs. 1 and 2: the rates, the models, the φc line.
fn rigid_legend<DB: DrawingBackend>(
    side: &DrawingArea<DB, Shift>,
    c: &FlowCurves,
    models: Models<'_>,
) -> DrawResult<()>
where
    DB::ErrorType: 'static,
{
    let mut entries = rate_entries(&by_rate(c));
    entries.push((
        Mark::Dashed(MODEL_BLUE),
        Bgp2011::new(models.phi_c).label().into(),
    ));
    if models.chevremont {
        entries.push((Mark::Line(BLACK), CHEVREMONT_LABEL[0].into()));
        entries.push((Mark::Blank, CHEVREMONT_LABEL[1].into()));
    }
    let phi_c = match models.phi_c_source {
        "" => format!("φ_{{c}} = {}", models.phi_c),
        source => format!("φ_{{c}} = {} ({source})", models.phi_c),
    };
    entries.push((Mark::Line(PHI_C_GREEN), phi_c));
    legend(side, (6, 60), Some("data ± 1 SEM"), &entries, 16.0)?;
    Ok(())
}

fn draw_viscosity<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    c: &FlowCurves,
    models: Models<'_>,
) -> DrawResult<()>
where
    DB::ErrorType: 'static,
{
    let (main, side) = with_legend_strip(root);
    let panels = main.split_evenly((1, 2));
    phi_panel(
        &panels[0],
        c,
        models,
        ("(a) shear viscosity", "η_{τ} = τ / η_{0}γ̇"),
        |p| (p.eta_tau, p.eta_tau_sem),
        |m, x| m.eta_tau(x),
    )?;
    phi_panel(
        &panels[1],
        c,
        models,
        ("(b) normal viscosity", "η_{p} = p / η_{0}γ̇"),
        |p| (p.eta_p, p.eta_p_sem),
        |m, x| m.eta_p(x),
    )?;
    rigid_legend(&side, c, models)
}

fn draw_friction<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    c: &FlowCurves,
    models: Models<'_>,
) -> DrawResult<()>
where
    DB::ErrorType: 'static,
{
    let (main, side) = with_legend_strip(root);
    phi_panel(
        &main,
        c,
        models,
        ("friction coefficient", "μ = η_{τ} / η_{p}"),
        |p| (p.mu, p.mu_sem),
        |m, x| m.mu(x),
    )?;
    rigid_legend(&side, c, models)
}

/// Fig. 1: η_τ and η_p against φ per γ̇* with their SEMs, the Boyer 2011 model (dashed blue)
/// and the φc line; `chevremont` adds the Chèvremont-type form (solid black, constants
/// unverified, see `models`).
pub fn viscosity(
    c: &FlowCurves,
    (phi_c, phi_c_source): (f64, &str),
    chevremont: bool,
    out: &Path,
    fig: &FigureOptions,
) -> Result<Vec<PathBuf>> {
    let models = Models {
        phi_c,
        phi_c_source,
        chevremont,
    };
    Ok(render!(out, (1900, 750), fig, draw_viscosity(c, models))?)
}

/// Fig. 2: μ against φ per γ̇* with its SEM, and the models as in [`viscosity`].
pub fn friction(
    c: &FlowCurves,
    (phi_c, phi_c_source): (f64, &str),
    chevremont: bool,
    out: &Path,
    fig: &FigureOptions,
) -> Result<Vec<PathBuf>> {
    let models = Models {
        phi_c,
        phi_c_source,
        chevremont,
    };
    Ok(render!(out, (1200, 780), fig, draw_friction(c, models))?)
}
