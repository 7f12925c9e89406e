//! The figure kit every plot uses (`analysis` figures and `charts`): the embedded font, PNG and
//! SVG written from one drawing, file names, and the axis-label number format.

use std::path::{Path, PathBuf};
use std::sync::Once;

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

/// Register the embedded font under [`FONT`] (once per process).
pub fn ensure_font() {
    static FONT_ONCE: Once = Once::new();
    FONT_ONCE.call_once(|| {
        let bytes: &'static [u8] = include_bytes!("../assets/fonts/DejaVuSans.ttf");
        plotters::style::register_font(FONT, FontStyle::Normal, bytes)
            .unwrap_or_else(|_| panic!("the embedded DejaVu Sans is a valid font"));
    });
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

/// Short scientific notation for axis labels: 1e-3, 3.2e-6 (a mantissa that rounds to 10
/// moves to the next power: 1e-5, never 10.0e-6).
pub fn sci(v: f64) -> String {
    if v == 0.0 {
        return "0".into();
    }
    let e = v.abs().log10().floor() as i32;
    let m = v / 10f64.powi(e);
    if (m - 1.0).abs() < 1e-6 {
        format!("1e{e}")
    } else if (m - 10.0).abs() < 1e-6 {
        format!("1e{}", e + 1)
    } else {
        format!("{m:.1}e{e}")
    }
}

/// Write `prefix.png` and `prefix.svg` with the same drawing function
/// `draw(&root, args…) -> Result<(), Box<dyn Error>>`; evaluates to
/// `Result<Vec<PathBuf>, E>` with the two paths, E the calling function's error type (one that a [`FigureError`] converts into) (`?` inside returns the error from
/// the calling function, converted to its error type).
macro_rules! render {
    ($prefix:expr, $size:expr, $draw:ident ( $($arg:expr),* )) => {{
        use plotters::prelude::*;
        use $crate::figure::plot_err;
        $crate::figure::ensure_font();
        let prefix: &std::path::Path = $prefix;
        let png = $crate::figure::suffixed(prefix, "png");
        let svg = $crate::figure::suffixed(prefix, "svg");
        if let Some(dir) = png.parent().filter(|d| !d.as_os_str().is_empty()) {
            std::fs::create_dir_all(dir).map_err(|e| plot_err(&png, e.to_string()))?;
        }
        {
            let root = BitMapBackend::new(&png, $size).into_drawing_area();
            root.fill(&WHITE).map_err(|e| plot_err(&png, e.to_string()))?;
            $draw(&root, $($arg),*).map_err(|e| plot_err(&png, e.to_string()))?;
            root.present().map_err(|e| plot_err(&png, e.to_string()))?;
        }
        {
            let root = SVGBackend::new(&svg, $size).into_drawing_area();
            root.fill(&WHITE).map_err(|e| plot_err(&svg, e.to_string()))?;
            $draw(&root, $($arg),*).map_err(|e| plot_err(&svg, e.to_string()))?;
            root.present().map_err(|e| plot_err(&svg, e.to_string()))?;
        }
        Ok::<Vec<std::path::PathBuf>, $crate::figure::FigureError>(vec![png, svg])
    }};
}
pub(crate) use render;

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sci_labels() {
        assert_eq!(sci(0.0), "0");
        assert_eq!(sci(1e-3), "1e-3");
        assert_eq!(sci(3.2e-6), "3.2e-6");
        assert_eq!(sci(-2.5e4), "-2.5e4");
        // A mantissa that rounds to 10 (log10 just below an integer) moves up a power.
        assert_eq!(sci(9.9999999e-6), "1e-5");
    }
}
