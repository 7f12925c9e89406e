//! The figure kit every plot uses (`analysis` figures and `charts`): the embedded font, the
//! output formats and size, axis-tick numbers (10ⁿ on logarithmic axes), error bars, labels with
//! sub- and superscripts, and legends drawn beside the data.

use std::ops::Range;
use std::path::{Path, PathBuf};
use std::sync::Once;

use plotters::coord::combinators::{BindKeyPoints, LogCoord, WithKeyPoints};
use plotters::coord::Shift;
use plotters::element::{ErrorBar, ErrorBarOrientH, ErrorBarOrientV};
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};
use plotters::style::FontStyle;

/// A figure that could not be drawn or written.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("figure {path}: {message}")]
pub struct FigureError {
    /// The output file.
    pub path: String,
    /// What went wrong.
    pub message: String,
}

/// The font family the figures use (DejaVu Sans, embedded in the binary).
pub const FONT: &str = "sans-serif";

/// DejaVu Sans, the one font of every figure.
const DEJAVU: &[u8] = include_bytes!("../assets/fonts/DejaVuSans.ttf");

/// Register the embedded font under [`FONT`] (once per process).
pub fn ensure_font() {
    static FONT_ONCE: Once = Once::new();
    FONT_ONCE.call_once(|| {
        plotters::style::register_font(FONT, FontStyle::Normal, DEJAVU)
            .unwrap_or_else(|_| panic!("the embedded DejaVu Sans is a valid font"));
    });
}

/// A file format a figure is written in.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum Format {
    /// Raster image.
    Png,
    /// Vector image, text as text.
    Svg,
    /// Vector document, converted from the SVG drawing with the embedded font.
    Pdf,
}

impl Format {
    /// The file extension.
    pub fn ext(self) -> &'static str {
        match self {
            Format::Png => "png",
            Format::Svg => "svg",
            Format::Pdf => "pdf",
        }
    }
}

/// How a command writes its figures: the formats, and a canvas size in place of each figure's
/// own (text keeps its size in pixels, so a larger canvas gives the data more room).
#[derive(Debug, Clone, PartialEq, Eq, clap::Args)]
pub struct FigureOptions {
    /// Figure formats, comma-separated: png, svg, pdf.
    #[arg(long = "format", value_enum, value_delimiter = ',', default_values = ["png", "svg"], global = true)]
    pub formats: Vec<Format>,
    /// Canvas size in pixels as WIDTHxHEIGHT, e.g. 1200x800 (default: each figure's own).
    #[arg(long, value_parser = parse_size, global = true)]
    pub size: Option<(u32, u32)>,
}

impl Default for FigureOptions {
    fn default() -> Self {
        Self {
            formats: vec![Format::Png, Format::Svg],
            size: None,
        }
    }
}

impl FigureOptions {
    /// Whether `f` is among the formats.
    pub fn wants(&self, f: Format) -> bool {
        self.formats.contains(&f)
    }
}

/// `WIDTHxHEIGHT` in pixels, each at least 200.
pub fn parse_size(s: &str) -> Result<(u32, u32), String> {
    let bad = || format!("`{s}` is not WIDTHxHEIGHT in pixels (e.g. 1200x800)");
    let (w, h) = s.trim().split_once(['x', 'X']).ok_or_else(bad)?;
    let w: u32 = w.trim().parse().map_err(|_| bad())?;
    let h: u32 = h.trim().parse().map_err(|_| bad())?;
    if w < 200 || h < 200 {
        return Err(format!(
            "`{s}`: width and height must be at least 200 pixels"
        ));
    }
    Ok((w, h))
}

/// `prefix.ext`.
pub fn suffixed(prefix: &Path, ext: &str) -> PathBuf {
    let mut s = prefix.as_os_str().to_owned();
    s.push(".");
    s.push(ext);
    PathBuf::from(s)
}

/// A figure that could not be drawn or written.
pub fn plot_err(path: &Path, message: String) -> FigureError {
    FigureError {
        path: path.display().to_string(),
        message,
    }
}

/// PDF from an SVG drawing, its text set in the embedded font (no system font is looked up).
pub fn svg_to_pdf(svg: &str) -> Result<Vec<u8>, String> {
    use svg2pdf::usvg;
    let mut fonts = usvg::fontdb::Database::new();
    fonts.load_font_data(DEJAVU.to_vec());
    fonts.set_sans_serif_family("DejaVu Sans");
    let opts = usvg::Options {
        font_family: "DejaVu Sans".into(),
        fontdb: std::sync::Arc::new(fonts),
        ..Default::default()
    };
    let tree = usvg::Tree::from_str(svg, &opts).map_err(|e| e.to_string())?;
    svg2pdf::to_pdf(
        &tree,
        svg2pdf::ConversionOptions::default(),
        svg2pdf::PageOptions::default(),
    )
    .map_err(|e| e.to_string())
}

/// Write `prefix.png`, `prefix.svg` and `prefix.pdf`, those that the [`FigureOptions`] ask for,
/// with the same drawing function `draw(&root, args…) -> Result<(), Box<dyn Error>>` on a
/// canvas of the options' size or else `$size`; evaluates to `Result<Vec<PathBuf>, FigureError>`
/// with the paths written (`?` inside returns the error from the calling function, converted to
/// its error type).
macro_rules! render {
    ($prefix:expr, $size:expr, $fig:expr, $draw:ident ( $($arg:expr),* )) => {{
        use plotters::prelude::*;
        use $crate::figure::{plot_err, suffixed, Format};
        $crate::figure::ensure_font();
        let prefix: &std::path::Path = $prefix;
        let fig: &$crate::figure::FigureOptions = $fig;
        let size: (u32, u32) = fig.size.unwrap_or($size);
        let mut written: Vec<std::path::PathBuf> = Vec::new();
        if let Some(dir) = prefix.parent().filter(|d| !d.as_os_str().is_empty()) {
            std::fs::create_dir_all(dir).map_err(|e| plot_err(prefix, e.to_string()))?;
        }
        if fig.wants(Format::Png) {
            let png = suffixed(prefix, "png");
            {
                let root = BitMapBackend::new(&png, size).into_drawing_area();
                root.fill(&WHITE).map_err(|e| plot_err(&png, e.to_string()))?;
                $draw(&root, $($arg),*).map_err(|e| plot_err(&png, e.to_string()))?;
                root.present().map_err(|e| plot_err(&png, e.to_string()))?;
            }
            written.push(png);
        }
        if fig.wants(Format::Svg) || fig.wants(Format::Pdf) {
            let svg = suffixed(prefix, "svg");
            let mut text = String::new();
            {
                let root = SVGBackend::with_string(&mut text, size).into_drawing_area();
                root.fill(&WHITE).map_err(|e| plot_err(&svg, e.to_string()))?;
                $draw(&root, $($arg),*).map_err(|e| plot_err(&svg, e.to_string()))?;
                root.present().map_err(|e| plot_err(&svg, e.to_string()))?;
            }
            if fig.wants(Format::Svg) {
                std::fs::write(&svg, &text).map_err(|e| plot_err(&svg, e.to_string()))?;
                written.push(svg);
            }
            if fig.wants(Format::Pdf) {
                let pdf = suffixed(prefix, "pdf");
                let bytes = $crate::figure::svg_to_pdf(&text).map_err(|e| plot_err(&pdf, e))?;
                std::fs::write(&pdf, bytes).map_err(|e| plot_err(&pdf, e.to_string()))?;
                written.push(pdf);
            }
        }
        Ok::<Vec<std::path::PathBuf>, $crate::figure::FigureError>(written)
    }};
}
pub(crate) use render;

/// Short scientific notation for file names and plain-text output: 1e-3, 3.2e-6 (a mantissa
/// that rounds to 10 moves to the next power: 1e-5, never 10.0e-6).
pub fn sci(v: f64) -> String {
    match mantissa_exponent(v) {
        Some((m, e)) => format!("{m}e{e}"),
        None => "0".into(),
    }
}

/// The mantissa (one decimal, "1" for an exact power of ten) and the exponent of `v`; `None` at 0.
fn mantissa_exponent(v: f64) -> Option<(String, i32)> {
    if v == 0.0 {
        return None;
    }
    let e = v.abs().log10().floor() as i32;
    let m = v / 10f64.powi(e);
    let sign = if v < 0.0 { "-" } else { "" };
    if (m.abs() - 1.0).abs() < 1e-6 {
        Some((format!("{sign}1"), e))
    } else if (m.abs() - 10.0).abs() < 1e-6 {
        Some((format!("{sign}1"), e + 1))
    } else {
        Some((format!("{m:.1}"), e))
    }
}

/// An integer in superscript digits: −3 → ⁻³.
pub fn superscript(n: i32) -> String {
    const DIGITS: [char; 10] = ['⁰', '¹', '²', '³', '⁴', '⁵', '⁶', '⁷', '⁸', '⁹'];
    let mut s = String::new();
    if n < 0 {
        s.push('⁻');
    }
    for c in n.unsigned_abs().to_string().chars() {
        s.push(DIGITS[c.to_digit(10).expect("a decimal digit") as usize]);
    }
    s
}

/// Scientific notation as typeset: 10⁻³, 3.2×10⁻⁶.
pub fn sci_sup(v: f64) -> String {
    match mantissa_exponent(v) {
        None => "0".into(),
        Some((m, e)) if m == "1" => format!("10{}", superscript(e)),
        Some((m, e)) if m == "-1" => format!("−10{}", superscript(e)),
        Some((m, e)) => format!("{}×10{}", m.replace('-', "−"), superscript(e)),
    }
}

/// The label of a tick of a logarithmic axis over a range: 10ⁿ at the powers of ten where the
/// range holds three or more of them; where it holds fewer, 1, 2 and 5 × 10ⁿ, as decimals
/// (0.2, 5, 20) between 10⁻³ and 10⁴; every other tick is a minor tick and has no label.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct LogTicks {
    /// Fewer than three powers of ten in the range: 2 × 10ⁿ and 5 × 10ⁿ are labelled too.
    fine: bool,
}

impl LogTicks {
    /// The ticks of a logarithmic axis over `range`.
    pub fn new(range: &Range<f64>) -> Self {
        let (lo, hi) = (range.start.min(range.end), range.start.max(range.end));
        let powers = if lo > 0.0 && hi.is_finite() {
            (hi.log10() + 1e-9).floor() - (lo.log10() - 1e-9).ceil() + 1.0
        } else {
            0.0
        };
        Self { fine: powers < 3.0 }
    }

    /// The label of the tick at `v` ("" for a minor tick).
    pub fn label(&self, v: f64) -> String {
        if !(v.is_finite() && v > 0.0) {
            return String::new();
        }
        let e = v.log10().round();
        let m = v / 10f64.powf(e);
        let on = |t: f64| (m - t).abs() < 1e-6 * t || (m * 10.0 - t).abs() < 1e-6 * t;
        if (m - 1.0).abs() < 1e-6 && !self.fine {
            sci_sup(v)
        } else if self.fine && (on(1.0) || on(2.0) || on(5.0)) {
            tick_number(v)
        } else {
            String::new()
        }
    }
}

impl LogTicks {
    /// The tick positions of a logarithmic axis over `range`: the labelled ones (bold grid
    /// lines) and the other m × 10ⁿ, m = 1 … 9 (light ones). plotters' own logarithmic key
    /// points start at the first power of ten inside the range, so that a range of less than a
    /// decade that holds one power (12 … 100) got a single tick; these cover the whole range.
    pub fn points(&self, range: &Range<f64>) -> (Vec<f64>, Vec<f64>) {
        let (lo, hi) = (range.start.min(range.end), range.start.max(range.end));
        let (mut bold, mut light) = (Vec::new(), Vec::new());
        if !(lo > 0.0 && hi.is_finite()) {
            return (bold, light);
        }
        for e in (lo.log10().floor() as i32)..=(hi.log10().ceil() as i32) {
            for m in 1..=9 {
                let v = f64::from(m) * 10f64.powi(e);
                if v < lo * (1.0 - 1e-12) || v > hi * (1.0 + 1e-12) {
                    continue;
                }
                if self.label(v).is_empty() {
                    light.push(v);
                } else {
                    bold.push(v);
                }
            }
        }
        (bold, light)
    }
}

/// A logarithmic axis over `range` with [`LogTicks::points`] as its ticks (label them with
/// [`LogTicks::label`]).
pub fn log_axis(range: Range<f64>) -> WithKeyPoints<LogCoord<f64>> {
    let (bold, light) = LogTicks::new(&range).points(&range);
    range
        .log_scale()
        .with_key_points(bold)
        .with_light_points(light)
}

/// A tick value 1, 2 or 5 × 10ⁿ as written on an axis: a decimal between 10⁻³ and 10⁴
/// (0.002, 0.5, 20), else 2×10⁵.
fn tick_number(v: f64) -> String {
    if (1e-3 * (1.0 - 1e-9)..1e4).contains(&v) {
        let digits = (-v.log10().floor()).max(0.0) as usize;
        format!("{v:.digits$}")
    } else {
        let e = v.log10().floor();
        let m = (v / 10f64.powf(e)).round();
        if m == 1.0 {
            sci_sup(v)
        } else {
            format!("{m}×10{}", superscript(e as i32))
        }
    }
}

/// The ends of a ±σ bar about `v`, the lower end kept at or above `floor` (a logarithmic axis
/// has no zero); `None` where σ is not a positive number.
pub fn error_span(v: f64, sigma: f64, floor: f64) -> Option<(f64, f64)> {
    if !(sigma.is_finite() && sigma > 0.0 && v.is_finite()) {
        return None;
    }
    Some(((v - sigma).max(floor), v + sigma))
}

/// The width in pixels of an error bar's caps.
const CAP: u32 = 7;

/// A vertical ±σ bar at (x, y), clipped at `floor` below.
pub fn y_bar(
    (x, y): (f64, f64),
    sigma: f64,
    floor: f64,
    color: RGBColor,
) -> Option<ErrorBar<f64, f64, ErrorBarOrientV<f64, f64>>> {
    error_span(y, sigma, floor)
        .map(|(lo, hi)| ErrorBar::new_vertical(x, lo, y, hi, color.stroke_width(1), CAP))
}

/// A horizontal ±σ bar at (x, y), clipped at `floor` on the left.
pub fn x_bar(
    (x, y): (f64, f64),
    sigma: f64,
    floor: f64,
    color: RGBColor,
) -> Option<ErrorBar<f64, f64, ErrorBarOrientH<f64, f64>>> {
    error_span(x, sigma, floor)
        .map(|(lo, hi)| ErrorBar::new_horizontal(y, lo, x, hi, color.stroke_width(1), CAP))
}

/// The vertical position of a piece of a label.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Script {
    /// On the baseline.
    Base,
    /// Lowered and smaller.
    Sub,
    /// Raised and smaller.
    Sup,
}

/// A run of a label in one script; `dot` marks a single letter with a dot above (a time
/// derivative, γ̇).
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Piece {
    /// The text.
    pub text: String,
    /// Where it sits.
    pub script: Script,
    /// A dot is drawn above it.
    pub dot: bool,
}

/// A label's pieces: `_{…}` is a subscript, `^{…}` a superscript, a letter followed by the
/// combining dot above (U+0307) is drawn with the dot set over it as a separate mark (the
/// raster text of plotters places combining marks after the letter, not over it).
pub fn parse_rich(s: &str) -> Vec<Piece> {
    let mut out: Vec<Piece> = Vec::new();
    let mut cur = String::new();
    let mut script = Script::Base;
    let flush = |cur: &mut String, script: Script, out: &mut Vec<Piece>| {
        if !cur.is_empty() {
            out.push(Piece {
                text: std::mem::take(cur),
                script,
                dot: false,
            });
        }
    };
    let mut chars = s.chars().peekable();
    while let Some(c) = chars.next() {
        match c {
            '_' | '^' if script == Script::Base && chars.peek() == Some(&'{') => {
                chars.next();
                flush(&mut cur, script, &mut out);
                script = if c == '_' { Script::Sub } else { Script::Sup };
            }
            '}' if script != Script::Base => {
                flush(&mut cur, script, &mut out);
                script = Script::Base;
            }
            _ if chars.peek() == Some(&'\u{307}') => {
                chars.next();
                flush(&mut cur, script, &mut out);
                out.push(Piece {
                    text: c.to_string(),
                    script,
                    dot: true,
                });
            }
            _ => cur.push(c),
        }
    }
    flush(&mut cur, script, &mut out);
    out
}

type DrawResult<T> = std::result::Result<T, Box<dyn std::error::Error>>;

/// The size of a piece's font at label size `size`.
fn piece_size(script: Script, size: f64) -> f64 {
    match script {
        Script::Base => size,
        Script::Sub | Script::Sup => (0.72 * size).round(),
    }
}

/// The shift of a piece off the line, in pixels towards the bottom of the text.
fn piece_shift(script: Script, size: f64) -> i32 {
    match script {
        Script::Base => 0,
        Script::Sub => (0.22 * size).round() as i32,
        Script::Sup => -(0.36 * size).round() as i32,
    }
}

/// The width in pixels of a label with sub- and superscripts.
pub fn rich_width<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    text: &str,
    size: f64,
) -> DrawResult<i32>
where
    DB::ErrorType: 'static,
{
    let mut w = 0;
    for p in parse_rich(text) {
        let style = TextStyle::from((FONT, piece_size(p.script, size)));
        w += area.estimate_text_size(&p.text, &style)?.0 as i32;
    }
    Ok(w)
}

/// Draw a label with sub- and superscripts ([`parse_rich`]) of font size `size`, its line
/// through `(x, y)` starting there (`centred`: centred there); `vertical` reads it bottom to top.
pub fn draw_rich<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    text: &str,
    (x, y): (i32, i32),
    size: f64,
    (centred, vertical): (bool, bool),
    color: RGBColor,
) -> DrawResult<()>
where
    DB::ErrorType: 'static,
{
    let width = rich_width(area, text, size)?;
    let mut along = if centred { -width / 2 } else { 0 };
    let place = |along: i32, shift: i32| {
        if vertical {
            (x + shift, y - along)
        } else {
            (x + along, y + shift)
        }
    };
    let styled = |s: f64| {
        let st = TextStyle::from((FONT, s))
            .color(&color)
            .pos(Pos::new(HPos::Left, VPos::Center));
        if vertical {
            st.transform(FontTransform::Rotate270)
        } else {
            st
        }
    };
    for p in parse_rich(text) {
        let s = piece_size(p.script, size);
        let style = styled(s);
        let w = area
            .estimate_text_size(&p.text, &TextStyle::from((FONT, s)))?
            .0 as i32;
        let shift = piece_shift(p.script, size);
        area.draw_text(&p.text, &style, place(along, shift))?;
        if p.dot {
            // A filled circle, not a glyph: the raster and the vector text place a dot glyph's
            // ink differently (the raster ignores side bearings), a shape lands alike in both.
            let lift = -(0.5 * s).round() as i32;
            let r = (0.06 * s).max(1.0).round() as i32;
            let at = place(along + w / 2 + (0.03 * s).round() as i32, shift + lift);
            area.draw(&Circle::new(at, r, color.filled()))?;
        }
        along += w;
    }
    Ok(())
}

/// Axis titles with sub- and superscripts, drawn on `area` around the plotting box `plot` of a
/// chart built on it (whose own `x_desc`/`y_desc` are left empty): the x title `gaps.0` pixels
/// below the box, the y title `gaps.1` pixels left of it, both centred on the box.
pub fn axis_titles<DB: DrawingBackend, CT: plotters::coord::CoordTranslate>(
    area: &DrawingArea<DB, Shift>,
    plot: &DrawingArea<DB, CT>,
    (x_title, y_title): (&str, &str),
    size: f64,
    gaps: (i32, i32),
) -> DrawResult<()>
where
    DB::ErrorType: 'static,
{
    let (ax, ay) = area.get_base_pixel();
    let (xr, yr) = plot.get_pixel_range();
    let (l, r, t, b) = (xr.start - ax, xr.end - ax, yr.start - ay, yr.end - ay);
    if !x_title.is_empty() {
        draw_rich(
            area,
            x_title,
            ((l + r) / 2, b + gaps.0),
            size,
            (true, false),
            BLACK,
        )?;
    }
    if !y_title.is_empty() {
        draw_rich(
            area,
            y_title,
            (l - gaps.1, (t + b) / 2),
            size,
            (true, true),
            BLACK,
        )?;
    }
    Ok(())
}

/// A caption with sub- and superscripts centred at the top of `area`; returns the area below it.
pub fn rich_caption<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    text: &str,
    size: f64,
) -> DrawResult<DrawingArea<DB, Shift>>
where
    DB::ErrorType: 'static,
{
    let (w, _) = area.dim_in_pixel();
    let h = (1.9 * size).round() as i32;
    draw_rich(
        area,
        text,
        (w as i32 / 2, h / 2 + 4),
        size,
        (true, false),
        BLACK,
    )?;
    Ok(area.margin(h, 0, 0, 0))
}

/// The symbol of a legend entry.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Mark {
    /// A filled circle (data).
    Dot(RGBColor),
    /// A filled square (data).
    Square(RGBColor),
    /// A solid line (a model or fit).
    Line(RGBColor),
    /// A dashed line.
    Dashed(RGBColor),
    /// A data point with its error bar.
    DotBar(RGBColor),
    /// No symbol: a row that continues the label above.
    Blank,
}

/// Draw a legend at `(x, y)` (top left) on `area`, one entry a row, labels with sub- and
/// superscripts; returns the y below the last row.
pub fn legend<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    (x, y): (i32, i32),
    title: Option<&str>,
    entries: &[(Mark, String)],
    size: f64,
) -> DrawResult<i32>
where
    DB::ErrorType: 'static,
{
    let row = (1.45 * size).round() as i32;
    let mut y = y;
    if let Some(t) = title {
        draw_rich(area, t, (x, y + row / 2), size, (false, false), BLACK)?;
        y += row + row / 4;
    }
    for (mark, label) in entries {
        let cy = y + row / 2;
        let (x0, x1, xc) = (x, x + 30, x + 15);
        match *mark {
            Mark::Dot(c) => area.draw(&Circle::new((xc, cy), 5, c.filled()))?,
            Mark::Square(c) => area.draw(&Rectangle::new(
                [(xc - 5, cy - 5), (xc + 5, cy + 5)],
                c.filled(),
            ))?,
            Mark::Line(c) => area.draw(&PathElement::new(
                vec![(x0, cy), (x1, cy)],
                c.stroke_width(3),
            ))?,
            Mark::Dashed(c) => {
                area.draw(&PathElement::new(
                    vec![(x0, cy), (x0 + 11, cy)],
                    c.stroke_width(3),
                ))?;
                area.draw(&PathElement::new(
                    vec![(x0 + 19, cy), (x1, cy)],
                    c.stroke_width(3),
                ))?;
            }
            Mark::DotBar(c) => {
                let h = row / 3;
                area.draw(&PathElement::new(
                    vec![(xc, cy - h), (xc, cy + h)],
                    c.stroke_width(1),
                ))?;
                area.draw(&PathElement::new(
                    vec![(xc - 4, cy - h), (xc + 4, cy - h)],
                    c.stroke_width(1),
                ))?;
                area.draw(&PathElement::new(
                    vec![(xc - 4, cy + h), (xc + 4, cy + h)],
                    c.stroke_width(1),
                ))?;
                area.draw(&Circle::new((xc, cy), 4, c.filled()))?;
            }
            Mark::Blank => {}
        }
        draw_rich(area, label, (x + 40, cy), size, (false, false), BLACK)?;
        y += row;
    }
    Ok(y)
}

#[cfg(test)]
mod tests {
    use super::*;
    use clap::Parser;

    #[test]
    fn sci_labels() {
        assert_eq!(sci(0.0), "0");
        assert_eq!(sci(1e-3), "1e-3");
        assert_eq!(sci(3.2e-6), "3.2e-6");
        assert_eq!(sci(-2.5e4), "-2.5e4");
        // A mantissa that rounds to 10 (log10 just below an integer) moves up a power.
        assert_eq!(sci(9.9999999e-6), "1e-5");
    }

    #[test]
    fn typeset_numbers() {
        assert_eq!(superscript(-12), "⁻¹²");
        assert_eq!(superscript(0), "⁰");
        assert_eq!(sci_sup(1e-3), "10⁻³");
        assert_eq!(sci_sup(3.1622776e-6), "3.2×10⁻⁶");
        assert_eq!(sci_sup(-2.5e4), "−2.5×10⁴");
        assert_eq!(sci_sup(1.0), "10⁰");
        assert_eq!(sci_sup(0.0), "0");
    }

    #[test]
    fn log_ticks_cover_a_range_of_less_than_a_decade() {
        // Fig. 1's shear viscosity spans 12 … 100: 20, 50 and 100 labelled, the rest light.
        let r = 12.0..100.0;
        let (bold, light) = LogTicks::new(&r).points(&r);
        assert_eq!(bold, vec![20.0, 50.0, 100.0]);
        assert_eq!(light, vec![30.0, 40.0, 60.0, 70.0, 80.0, 90.0]);
        let wide = 1e-9..1e-2;
        let (bold, light) = LogTicks::new(&wide).points(&wide);
        assert_eq!(bold.len(), 8);
        assert_eq!(light.len(), 7 * 8);
    }

    #[test]
    fn log_ticks_label_powers_of_ten_only() {
        let t = LogTicks::new(&(1e-9..1e-2));
        assert_eq!(t.label(1e-3), "10⁻³");
        assert_eq!(t.label(1e6), "10⁶");
        // Minor ticks (and a rounding neighbour of a power) carry no label.
        assert_eq!(t.label(2e-3), "");
        assert_eq!(t.label(5e-3), "");
        assert_eq!(t.label(0.99999999e-3), "10⁻³");
        assert_eq!(t.label(0.0), "");
        // Over fewer than three powers of ten, 2 and 5 × 10ⁿ are labelled too; 3 × 10ⁿ is not.
        let f = LogTicks::new(&(0.15..0.9));
        assert_eq!(f.label(0.2), "0.2");
        assert_eq!(f.label(0.5), "0.5");
        assert_eq!(f.label(0.3), "");
        assert_eq!(LogTicks::new(&(0.05..5.0)).label(0.1), "0.1");
        assert_eq!(LogTicks::new(&(0.5..20.0)).label(20.0), "20");
        assert_eq!(LogTicks::new(&(1e-5..5e-4)).label(2e-5), "2×10⁻⁵");
        assert_eq!(LogTicks::new(&(1e-5..5e-4)).label(1e-4), "10⁻⁴");
        assert_eq!(LogTicks::new(&(0.5..200.0)).label(2.0), "");
    }

    #[test]
    fn error_bars_span_one_sigma_above_the_floor() {
        assert_eq!(error_span(10.0, 2.0, 0.0), Some((8.0, 12.0)));
        // On a log axis the lower end stops at the axis.
        assert_eq!(error_span(1.0, 3.0, 0.01), Some((0.01, 4.0)));
        assert_eq!(error_span(1.0, f64::NAN, 0.0), None);
        assert_eq!(error_span(1.0, 0.0, 0.0), None);
        assert!(y_bar((0.5, 10.0), 2.0, 0.0, BLACK).is_some());
        assert!(x_bar((0.5, 10.0), -1.0, 0.0, BLACK).is_none());
    }

    #[test]
    fn rich_labels_split_into_scripts() {
        let p = parse_rich("η_{τ} = τ/η_{0}γ̇");
        let texts: Vec<(&str, Script, bool)> = p
            .iter()
            .map(|q| (q.text.as_str(), q.script, q.dot))
            .collect();
        assert_eq!(
            texts,
            vec![
                ("η", Script::Base, false),
                ("τ", Script::Sub, false),
                (" = τ/η", Script::Base, false),
                ("0", Script::Sub, false),
                ("γ", Script::Base, true),
            ]
        );
        let p = parse_rich("p*/γ̇*^{y/zν}");
        assert_eq!(p.last().unwrap().text, "y/zν");
        assert_eq!(p.last().unwrap().script, Script::Sup);
        // A lone underscore is text.
        assert_eq!(parse_rich("a_b")[0].text, "a_b");
    }

    #[derive(Debug, Parser)]
    struct Cli {
        #[command(flatten)]
        fig: FigureOptions,
    }

    #[test]
    fn format_and_size_options_parse() {
        let c = Cli::try_parse_from(["x"]).unwrap();
        assert_eq!(c.fig, FigureOptions::default());
        let c = Cli::try_parse_from(["x", "--format", "pdf,png", "--size", "1200x800"]).unwrap();
        assert_eq!(c.fig.formats, vec![Format::Pdf, Format::Png]);
        assert_eq!(c.fig.size, Some((1200, 800)));
        let e = Cli::try_parse_from(["x", "--format", "png,jpg"]).unwrap_err();
        assert!(e.to_string().contains("'jpg'"), "{e}");
        let e = Cli::try_parse_from(["x", "--size", "1200"]).unwrap_err();
        assert!(e.to_string().contains("`1200` is not WIDTHxHEIGHT"), "{e}");
        assert!(parse_size("100x800").is_err());
    }

    #[test]
    fn pdf_embeds_the_text_in_the_embedded_font() {
        let svg = r#"<svg width="200" height="100" viewBox="0 0 200 100" xmlns="http://www.w3.org/2000/svg"><text x="10" y="50" font-family="sans-serif" font-size="20">γ̇* = 10⁻³</text></svg>"#;
        let pdf = svg_to_pdf(svg).unwrap();
        assert!(pdf.starts_with(b"%PDF"));
        assert!(
            pdf.windows(8).any(|w| w == b"DejaVuSa"),
            "the font is embedded"
        );
    }
}
