//! A headless flight's figures: the paper's Figures 6–8 and an overview, as SVG (plotters, in
//! `svg_style`'s look), and an index.html showing them with the run's summary.
//!
//! Everything is a function of flight.csv's rows (and the page's words), so whatever wrote the
//! log — `scenario`, a sweep's re-flown run, a replay — draws the same figures from it:
//! - `render(csv, page)` → the files by name (pure; the same log gives the same bytes);
//! - `write_dir(dir, page)` reads `dir/flight.csv` and writes them beside it.
//!
//! Beside `debrief` and `sweep` in the house: it imports nothing of the simulator (the columns
//! are looked up by name), only the shared look.

mod data;
mod page;
mod panel;
mod thin;
mod time_plots;
mod trajectory;

#[cfg(test)]
mod tests;

use std::path::{Path, PathBuf};

pub use data::{FlightData, MIN_SPEED_MPS, REQUIRED, aero_angles, flight_angles};

/// The flight log the figures are drawn from, in the folder they are written to.
pub const CSV: &str = "flight.csv";
/// The page showing them.
pub const INDEX_HTML: &str = "index.html";

/// One figure: its file name and title, and the SVG.
#[derive(Clone, Debug, PartialEq)]
pub struct Figure {
    pub file: &'static str,
    pub title: &'static str,
    pub svg: String,
}

/// What the page says about the run besides its figures.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Page {
    /// The page's heading ("Scenario paper").
    pub title: String,
    /// A sentence under it (the scenario's description); may be empty.
    pub description: String,
    /// Preformatted text: the run's summary as the command printed it.
    pub summary: String,
}

/// A figure's drawing: the log → its SVG.
type Draw = fn(&FlightData) -> Result<String, String>;

/// The figures' files, titles and drawing functions, in the page's order.
const FIGURES: [(&str, &str, Draw); 4] = [
    (
        "fig6_euler.svg",
        "Fig. 6: yaw, pitch, roll",
        time_plots::euler,
    ),
    (
        "fig7_angles.svg",
        "Fig. 7: Euler, flight and aerodynamic angles",
        time_plots::angles,
    ),
    (
        "fig8_trajectory.svg",
        "Fig. 8: 3-D trajectory",
        trajectory::trajectory,
    ),
    (
        "overview.svg",
        "Overview: position, rotor speeds, thrust and mass",
        time_plots::overview,
    ),
];

/// The file names `render` and `write_dir` produce, index.html last.
pub fn file_names() -> Vec<&'static str> {
    FIGURES.iter().map(|f| f.0).chain([INDEX_HTML]).collect()
}

/// The four figures of a flight log.
pub fn draw(data: &FlightData) -> Result<Vec<Figure>, String> {
    FIGURES
        .iter()
        .map(|(file, title, draw)| {
            Ok(Figure {
                file,
                title,
                svg: draw(data).map_err(|e| format!("{file}: {e}"))?,
            })
        })
        .collect()
}

/// flight.csv's text → every file (the figures, then index.html) as (name, contents).
pub fn render(csv: &str, page: &Page) -> Result<Vec<(&'static str, String)>, String> {
    let data = FlightData::parse(csv).map_err(|e| format!("{CSV}: {e}"))?;
    let figures = draw(&data)?;
    let index = page::index_html(page, &figures);
    Ok(figures
        .into_iter()
        .map(|f| (f.file, f.svg))
        .chain([(INDEX_HTML, index)])
        .collect())
}

/// Reads `dir/flight.csv` and writes the figures and index.html beside it (each atomically).
/// Returns the paths written, index.html last.
pub fn write_dir(dir: &Path, page: &Page) -> Result<Vec<PathBuf>, String> {
    let csv_path = dir.join(CSV);
    let csv = std::fs::read_to_string(&csv_path)
        .map_err(|e| format!("{}: cannot read: {e}", csv_path.display()))?;
    let files = render(&csv, page).map_err(|e| format!("{}: {e}", dir.display()))?;
    files
        .into_iter()
        .map(|(name, text)| {
            let path = dir.join(name);
            crate::files::write_atomically(&path, &text)
                .map_err(|e| format!("{}: cannot write: {e}", path.display()))?;
            Ok(path)
        })
        .collect()
}
