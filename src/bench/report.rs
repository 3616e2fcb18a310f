//! What every section of the benchmark reports with: the machine's name,
//! log-axis labels, and the plots' canvas and legend.

use std::path::Path;

/// The machine, for the report: cores, architecture and CPU model.
pub(crate) fn machine() -> String {
    let model = std::fs::read_to_string("/proc/cpuinfo")
        .ok()
        .and_then(|info| {
            info.lines()
                .find_map(|l| l.strip_prefix("model name"))
                .map(|l| l.trim_start_matches([' ', '\t', ':']).to_owned())
        });
    let cores = std::thread::available_parallelism().map_or(0, |n| n.get());
    match model {
        Some(model) => format!("{cores} cores, {}, {model}", std::env::consts::ARCH),
        None => format!("{cores} cores, {}", std::env::consts::ARCH),
    }
}

/// `v` to two significant digits, as a log axis labels it.
pub(crate) fn significant(v: f64) -> String {
    let decimals = (1 - v.log10().floor() as i32).max(0) as usize;
    format!("{v:.decimals$}")
}

/// Draws a `size` plot titled `title` with `draw` (plotters on a bitmap,
/// labels in egui's font) and saves it as a PNG at `path`.
pub(crate) fn save_plot(
    path: &Path,
    (width, height): (u32, u32),
    title: &str,
    draw: impl FnOnce(
        &plotters::drawing::DrawingArea<
            plotters::prelude::BitMapBackend<'_>,
            plotters::coord::Shift,
        >,
    ) -> Result<(), String>,
) -> Result<(), String> {
    use plotters::prelude::*;

    plotters::style::register_font(
        "sans-serif",
        FontStyle::Normal,
        epaint_default_fonts::UBUNTU_LIGHT,
    )
    .map_err(|_| "the plot's font does not load")?;
    let mut pixels = vec![0u8; (width * height * 3) as usize];
    {
        let root = BitMapBackend::with_buffer(&mut pixels, (width, height)).into_drawing_area();
        let err = |e: DrawingAreaErrorKind<_>| e.to_string();
        root.fill(&WHITE).map_err(err)?;
        let root = root.titled(title, ("sans-serif", 26)).map_err(err)?;
        draw(&root)?;
        root.present().map_err(err)?;
    }
    image::RgbImage::from_raw(width, height, pixels)
        .ok_or("the plot's buffer has the wrong size")?
        .save(path)
        .map_err(|e| format!("{}: {e}", path.display()))
}

/// The series' legend at `position` of `chart`, in a pale box: the bench's
/// time-to-error plots draw it alike.
pub(crate) fn draw_legend<'a, DB, CT>(
    chart: &mut plotters::chart::ChartContext<'a, DB, CT>,
    position: plotters::chart::SeriesLabelPosition,
) -> Result<(), String>
where
    DB: plotters::prelude::DrawingBackend + 'a,
    CT: plotters::coord::CoordTranslate,
{
    use plotters::prelude::*;

    chart
        .configure_series_labels()
        .position(position)
        .background_style(WHITE.mix(0.8))
        .border_style(BLACK)
        .label_font(("sans-serif", 14))
        .draw()
        .map_err(|e| e.to_string())
}
