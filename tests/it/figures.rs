//! Figure geometry read back from the SVG the plot module writes: snapshot disks lie inside
//! the wall at their true size, the magnified panel sits beside the container.

use crate::common::{engine, scene, tmp_dir};
use granclust::plot::{SnapshotFigure, both};

/// `<circle cx cy r fill>` of every circle in an SVG text.
fn circles(svg: &str) -> Vec<(f64, f64, f64, String)> {
    let attr = |tag: &str, name: &str| -> String {
        let key = format!(" {name}=\"");
        let start = tag.find(&key).unwrap_or_else(|| panic!("{name} missing in {tag}")) + key.len();
        tag[start..].split('"').next().unwrap().to_string()
    };
    svg.split("<circle")
        .skip(1)
        .map(|t| {
            let tag = &t[..t.find("/>").unwrap()];
            let num = |n: &str| attr(tag, n).parse::<f64>().unwrap();
            (num("cx"), num("cy"), num("r"), attr(tag, "fill"))
        })
        .collect()
}

#[test]
fn snapshot_disks_lie_inside_the_wall_at_their_true_size() {
    for (n, radius, target) in [(700, 25.0, 800), (2761, 100.0, 800), (300, 20.0, 560), (40, 4.0, 800)] {
        let s = scene(&format!(
            "[container]\nradius = {radius}\n[particles]\nn = {n}\n[collisions]\nrestitution = 0.9\n[run]\nproduction = 1\n"
        ));
        let mut e = engine(&s);
        e.advance_to(30.0).unwrap();
        let (x, _) = e.state();
        let fig = SnapshotFigure {
            title: "t",
            x: &x,
            radius,
            diameter: 1.0,
            inset_at: [0.3 * radius, 0.0],
            inset_side: 14.0,
            target_px: target,
        };
        let dir = tmp_dir("snapshot-geometry");
        both(&dir, "snap", fig.size(), &fig).unwrap();
        let all = circles(&std::fs::read_to_string(dir.join("snap.svg")).unwrap());
        // The wall: a ring of two concentric filled circles, black at R + 1 px and white at
        // R − 1 px, drawn first.
        let (outer, inner) = (&all[0], &all[1]);
        assert_eq!((outer.3.as_str(), inner.3.as_str()), ("#000000", "#FFFFFF"), "N = {n}");
        assert_eq!((outer.0, outer.1, outer.2 - 1.0), (inner.0, inner.1, inner.2 + 1.0), "N = {n}");
        let (wx, wy, wr) = (outer.0, outer.1, outer.2 - 1.0);
        let scale = wr / radius; // pixels per unit, in the figure's own coordinates
        assert_eq!(scale, fig.px_per_unit(), "N = {n}");
        // The container's disks: true diameter, exactly N of them, every centre within
        // R − d/2 of the wall's centre (1 px for the rounding of a centre to a pixel).
        let disk_r = 0.5 * scale;
        let disks: Vec<_> = all[2..].iter().filter(|c| c.3 != "none" && c.2 == disk_r).collect();
        assert_eq!(disks.len(), n, "N = {n}: disks of radius {disk_r} px");
        for (cx, cy, _, _) in &disks {
            let r = ((cx - wx).powi(2) + (cy - wy).powi(2)).sqrt();
            assert!(r <= (radius - 0.5) * scale + 1.0, "N = {n}: a disk centre {r} px from the centre, wall {wr}");
        }
        // The magnified disks are larger and all to the right of the container.
        let inset: Vec<_> = all[2..].iter().filter(|c| c.3 != "none" && c.2 > disk_r).collect();
        assert!(!inset.is_empty(), "N = {n}");
        assert!(inset.iter().all(|c| c.0 - c.2 > wx + wr), "N = {n}: the magnified panel overlaps the container");
    }
}
