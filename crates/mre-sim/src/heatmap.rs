//! SVG heat maps: a grid of cells coloured by value, each cell labelled with its number
//! (plotters, SVG backend). Used for the suite's index tables (controllers × records).

use std::path::Path;

use plotters::prelude::*;

use crate::plots::PlotError;

/// One heat map: `values[row][col]`, NaN cells drawn grey and labelled `–`.
#[derive(Debug, Clone)]
pub struct HeatMap<'a> {
    /// Panel title.
    pub title: String,
    /// Row labels (top to bottom).
    pub rows: &'a [String],
    /// Column labels (left to right).
    pub cols: &'a [String],
    /// The values, one inner vector per row.
    pub values: Vec<Vec<f64>>,
}

/// Colour of a ratio: from white at 1 towards green below (better than the reference) and
/// red above, on a log scale saturating at 0.5 and 2.
fn colour(v: f64) -> RGBColor {
    if !v.is_finite() {
        return RGBColor(200, 200, 200);
    }
    let t = (v.max(1e-9).log2()).clamp(-1.0, 1.0);
    let towards = |target: (f64, f64, f64)| {
        let k = t.abs();
        let mix = |c: f64| (255.0 + (c - 255.0) * k + 0.5) as u8;
        RGBColor(mix(target.0), mix(target.1), mix(target.2))
    };
    if t < 0.0 {
        towards((40.0, 160.0, 60.0))
    } else {
        towards((215.0, 40.0, 40.0))
    }
}

/// Writes heat maps stacked vertically into one SVG file; values are ratios (1 = reference).
pub fn save_heatmaps(path: &Path, title: &str, maps: &[HeatMap]) -> Result<(), PlotError> {
    let Some(first) = maps.first() else {
        return Err(PlotError::NoPanels {
            title: title.into(),
        });
    };
    let err = |e: DrawingAreaErrorKind<std::io::Error>| PlotError::Draw {
        path: path.to_path_buf(),
        message: format!("{e:?}"),
    };
    let (cell_w, cell_h, left, top) = (92u32, 26u32, 150u32, 70u32);
    let panel_h = top + cell_h * first.rows.len() as u32 + 20;
    // Wide enough for the titles too (about 0.62 em per character in bold sans-serif, 0.55 em
    // in regular): a figure narrower than its title is cut off by the viewer.
    let text_w = |s: &str, px: f64, em: f64| (s.chars().count() as f64 * px * em) as u32 + 30;
    let width = maps
        .iter()
        .map(|m| text_w(&m.title, 16.0, 0.55))
        .chain([
            text_w(title, 20.0, 0.62),
            left + cell_w * first.cols.len() as u32 + 20,
        ])
        .max()
        .unwrap_or(0);
    let height = 50 + panel_h * maps.len() as u32;
    let root = SVGBackend::new(path, (width, height)).into_drawing_area();
    root.fill(&WHITE).map_err(err)?;
    root.draw(&Text::new(
        title.to_string(),
        (10, 12),
        ("sans-serif", 20).into_font().style(FontStyle::Bold),
    ))
    .map_err(err)?;
    for (m, map) in maps.iter().enumerate() {
        let y0 = 50 + panel_h as i32 * m as i32;
        root.draw(&Text::new(
            map.title.clone(),
            (10, y0),
            ("sans-serif", 16).into_font(),
        ))
        .map_err(err)?;
        for (c, label) in map.cols.iter().enumerate() {
            let x = left as i32 + (cell_w * c as u32) as i32 + 4;
            root.draw(&Text::new(
                label.clone(),
                (x, y0 + top as i32 - 22),
                ("sans-serif", 12).into_font(),
            ))
            .map_err(err)?;
        }
        for (r, label) in map.rows.iter().enumerate() {
            let y = y0 + top as i32 + (cell_h * r as u32) as i32;
            root.draw(&Text::new(
                label.clone(),
                (10, y + 7),
                ("sans-serif", 13).into_font(),
            ))
            .map_err(err)?;
            for c in 0..map.cols.len() {
                let v = map
                    .values
                    .get(r)
                    .and_then(|row| row.get(c))
                    .copied()
                    .unwrap_or(f64::NAN);
                let x = left as i32 + (cell_w * c as u32) as i32;
                root.draw(&Rectangle::new(
                    [(x, y), (x + cell_w as i32 - 2, y + cell_h as i32 - 2)],
                    colour(v).filled(),
                ))
                .map_err(err)?;
                let text = if v.is_finite() {
                    format!("{v:.3}")
                } else {
                    "–".into()
                };
                root.draw(&Text::new(
                    text,
                    (x + 24, y + 7),
                    ("sans-serif", 12).into_font(),
                ))
                .map_err(err)?;
            }
        }
    }
    root.present().map_err(err)?;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn writes_an_svg_with_every_cell_and_refuses_none() {
        let dir = std::env::temp_dir().join(format!("mre-heatmap-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let p = dir.join("h.svg");
        let rows = vec!["a".to_string(), "b".to_string()];
        let cols = vec!["x".to_string(), "y".to_string(), "z".to_string()];
        let map = HeatMap {
            title: "t".into(),
            rows: &rows,
            cols: &cols,
            values: vec![vec![0.5, 1.0, 2.0], vec![f64::NAN, 0.9, 1.1]],
        };
        save_heatmaps(&p, "test", &[map]).unwrap();
        let svg = std::fs::read_to_string(&p).unwrap();
        for label in ["0.500", "2.000", "0.900", "–"] {
            assert!(svg.contains(label), "{label}");
        }
        assert!(save_heatmaps(&p, "none", &[]).is_err());
        assert_eq!(colour(1.0), RGBColor(255, 255, 255));
        assert!(colour(0.5).1 > colour(0.5).0, "green below 1");
        assert!(colour(2.0).0 > colour(2.0).1, "red above 1");
    }
}
