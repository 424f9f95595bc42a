//! Fig. 1: snapshots of the cluster at the sweep's N, disks to scale.

use super::*;

/// A row of `fig1_snapshots.csv`: a disk centre (positions in d, origin at the circle's centre).
#[derive(Debug, Clone, Default, Serialize, Deserialize)]
pub struct Fig1Row {
    /// N of the run.
    pub n: usize,
    /// x / d.
    pub x_over_d: f64,
    /// y / d.
    pub y_over_d: f64,
}

/// Fig. 1: the last snapshot of the first seed at three N.
pub(super) fn fig1(cx: &mut Ctx) -> Result<()> {
    let ns: Vec<usize> = cx.runs.iter().map(|r| r.n).collect();
    let pick = spread(&ns, 3);
    let mut frames = vec![];
    let mut csv: Vec<Fig1Row> = vec![];
    for &n in &pick {
        let dir = &cx.dirs(n)[0];
        let s = snapshot::read(&dir.join("snapshots.bin")).with_context(|| dir.display().to_string())?;
        let last = s.frames.last().ok_or_else(|| crate::err!("{}: no snapshots", dir.display()))?;
        let x: Vec<[f64; 2]> = last.x.clone();
        csv.extend(x.iter().map(|p| Fig1Row { n, x_over_d: p[0], y_over_d: p[1] }));
        frames.push((n, x));
    }
    let titles: Vec<String> = frames.iter().map(|(n, _)| format!("N = {n}")).collect();
    let panels: Vec<SnapshotFigure> = frames
        .iter()
        .zip(&titles)
        .map(|((_, x), t)| {
            let k = x.len().max(1) as f64;
            let com = x.iter().fold([0.0, 0.0], |a, p| [a[0] + p[0] / k, a[1] + p[1] / k]);
            SnapshotFigure {
                title: t,
                x,
                radius: cx.radius,
                diameter: cx.diameter,
                inset_at: com,
                inset_side: 14.0 * cx.diameter,
                target_px: 560,
            }
        })
        .collect();
    let (w, h) = panels.first().map_or((600, 600), |p| p.size());
    both(&cx.out, "fig1_snapshots", (w * panels.len() as u32, h), &Panels { panels })?;
    table::write(&cx.out.join("fig1_snapshots.csv"), &csv)?;
    cx.entry("fig1_snapshots", "fig1_snapshots.csv", &format!("Fig. 1: the last snapshot at N = {pick:?} (first seed), disks to scale, inset magnifying the centre of mass"));
    Ok(())
}
