//! PNG figures drawn by the program (plotters, bitmap backend; text through the system's
//! fonts): the convergence of a study and time histories of designs side by side.

use super::study::Record;
use crate::simulate::Table;
use plotters::prelude::*;
use std::path::Path;

const COLOURS: [RGBColor; 5] = [
    RGBColor(120, 120, 120),
    RGBColor(31, 119, 180),
    RGBColor(214, 39, 40),
    RGBColor(44, 160, 44),
    RGBColor(148, 103, 189),
];

fn range(values: impl Iterator<Item = f64>) -> (f64, f64) {
    let (lo, hi) = values
        .filter(|v| v.is_finite())
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), v| {
            (lo.min(v), hi.max(v))
        });
    if !lo.is_finite() {
        return (0.0, 1.0);
    }
    let pad = ((hi - lo) * 0.05).max(1e-12 * hi.abs().max(1.0));
    (lo - pad, hi + pad)
}

fn failed(e: impl std::fmt::Display, path: &Path) -> String {
    format!("{}: {e}", path.display())
}

type Chart<'a> = ChartContext<
    'a,
    BitMapBackend<'a>,
    Cartesian2d<plotters::coord::types::RangedCoordf64, plotters::coord::types::RangedCoordf64>,
>;

/// The series labels in a box.
fn legend(chart: &mut Chart, path: &Path) -> Result<(), String> {
    chart
        .configure_series_labels()
        .background_style(WHITE.mix(0.8))
        .border_style(BLACK)
        .draw()
        .map_err(|e| failed(e, path))
}

/// Every feasible evaluation's objective (dots) and the best so far (line), against the
/// evaluation number; `maximize` flips "best".
pub fn convergence(
    path: &Path,
    title: &str,
    records: &[Record],
    objective_label: &str,
    maximize: bool,
) -> Result<(), String> {
    let points: Vec<(f64, f64)> = records
        .iter()
        .filter(|r| r.feasible() && r.objective.is_finite())
        .map(|r| (r.id as f64, r.objective))
        .collect();
    let mut best_line = Vec::new();
    let mut best: Option<f64> = None;
    for &(x, y) in &points {
        let better = best.is_none_or(|b| if maximize { y > b } else { y < b });
        if better {
            best = Some(y);
        }
        best_line.push((x, best.unwrap_or(y)));
    }
    let root = BitMapBackend::new(path, (1000, 600)).into_drawing_area();
    root.fill(&WHITE).map_err(|e| failed(e, path))?;
    let (y0, y1) = range(points.iter().map(|p| p.1));
    let x1 = records.len().max(2) as f64;
    let mut chart = ChartBuilder::on(&root)
        .caption(title, ("sans-serif", 26))
        .margin(15)
        .x_label_area_size(45)
        .y_label_area_size(80)
        .build_cartesian_2d(0.0..x1, y0..y1)
        .map_err(|e| failed(e, path))?;
    chart
        .configure_mesh()
        .x_desc("evaluation")
        .y_desc(objective_label)
        .draw()
        .map_err(|e| failed(e, path))?;
    chart
        .draw_series(
            points
                .iter()
                .map(|&p| Circle::new(p, 2, COLOURS[0].filled())),
        )
        .map_err(|e| failed(e, path))?
        .label("feasible evaluations")
        .legend(|(x, y)| Circle::new((x + 10, y), 3, COLOURS[0].filled()));
    chart
        .draw_series(LineSeries::new(best_line, COLOURS[1].stroke_width(3)))
        .map_err(|e| failed(e, path))?
        .label("best so far")
        .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], COLOURS[1].stroke_width(3)));
    legend(&mut chart, path)?;
    root.present().map_err(|e| failed(e, path))
}

/// One panel per column of `columns`, each with the time history of every run.
pub fn histories(
    path: &Path,
    title: &str,
    columns: &[String],
    runs: &[(&str, &Table)],
) -> Result<(), String> {
    let height = 60 + 260 * columns.len() as u32;
    let root = BitMapBackend::new(path, (1100, height)).into_drawing_area();
    root.fill(&WHITE).map_err(|e| failed(e, path))?;
    let (top, body) = root.split_vertically(50);
    top.titled(title, ("sans-serif", 26))
        .map_err(|e| failed(e, path))?;
    let panels = body.split_evenly((columns.len().max(1), 1));
    for (panel, column) in panels.iter().zip(columns) {
        let series: Vec<(&str, Vec<(f64, f64)>)> = runs
            .iter()
            .filter_map(|(label, table)| {
                let t = table.column("time")?;
                let v = table.column(column)?;
                Some((*label, t.into_iter().zip(v).collect()))
            })
            .collect();
        let (t0, t1) = range(series.iter().flat_map(|(_, s)| s.iter().map(|p| p.0)));
        let (y0, y1) = range(series.iter().flat_map(|(_, s)| s.iter().map(|p| p.1)));
        let mut chart = ChartBuilder::on(panel)
            .margin(10)
            .x_label_area_size(35)
            .y_label_area_size(80)
            .build_cartesian_2d(t0..t1, y0..y1)
            .map_err(|e| failed(e, path))?;
        chart
            .configure_mesh()
            .x_desc("time [s]")
            .y_desc(column.as_str())
            .draw()
            .map_err(|e| failed(e, path))?;
        for (k, (label, points)) in series.into_iter().enumerate() {
            let colour = COLOURS[k % COLOURS.len()];
            chart
                .draw_series(LineSeries::new(
                    points,
                    colour.stroke_width(if k == 0 { 1 } else { 2 }),
                ))
                .map_err(|e| failed(e, path))?
                .label(label)
                .legend(move |(x, y)| {
                    PathElement::new(vec![(x, y), (x + 20, y)], colour.stroke_width(2))
                });
        }
        legend(&mut chart, path)?;
    }
    root.present().map_err(|e| failed(e, path))
}

/// Grouped bars: one group per metric, one bar per configuration (Table 1 at a glance).
pub fn bars(
    path: &Path,
    title: &str,
    metric: &str,
    labels: &[&str],
    values: &[f64],
) -> Result<(), String> {
    let root = BitMapBackend::new(path, (900, 500)).into_drawing_area();
    root.fill(&WHITE).map_err(|e| failed(e, path))?;
    let top = values
        .iter()
        .copied()
        .filter(|v| v.is_finite())
        .fold(0.0, f64::max)
        * 1.15;
    let mut chart = ChartBuilder::on(&root)
        .caption(title, ("sans-serif", 24))
        .margin(15)
        .x_label_area_size(40)
        .y_label_area_size(70)
        .build_cartesian_2d((0..labels.len()).into_segmented(), 0.0..top.max(1e-12))
        .map_err(|e| failed(e, path))?;
    chart
        .configure_mesh()
        .y_desc(metric)
        .x_label_formatter(&|v| match v {
            SegmentValue::CenterOf(k) => labels.get(*k).map_or(String::new(), |s| s.to_string()),
            _ => String::new(),
        })
        .draw()
        .map_err(|e| failed(e, path))?;
    chart
        .draw_series(values.iter().enumerate().map(|(k, &v)| {
            let colour = COLOURS[k % COLOURS.len()];
            let mut bar = Rectangle::new(
                [
                    (SegmentValue::Exact(k), 0.0),
                    (SegmentValue::Exact(k + 1), v),
                ],
                colour.filled(),
            );
            bar.set_margin(0, 0, 20, 20);
            bar
        }))
        .map_err(|e| failed(e, path))?;
    root.present().map_err(|e| failed(e, path))
}
