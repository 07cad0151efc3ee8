//! The figures people read: in every panel of every figure the commands write, the legend
//! stands outside the plot area, lists each drawn object once, and each object has its own
//! colour; the figures show what the run did (the EKF estimate, OC entry starts, the solve's
//! target, 3D panels, obstacles in the legend).

mod common;

/// A panel of an SVG written by `rov_oc::report::svg`.
#[derive(Debug)]
struct Panel {
    title: String,
    /// Plot area `x, y, w, h` (px).
    area: [f64; 4],
    /// Drawn layers: label, colour, number of drawn elements.
    layers: Vec<(String, String, usize)>,
    /// Legend entries: label, colour, leftmost x of what the entry draws (px).
    legend: Vec<(String, String, f64)>,
    /// Tick labels: x (px) of those under the plot, y (px) of those left of it.
    ticks: (Vec<f64>, Vec<f64>),
    /// Metres per pixel equal on both axes (one axis is widened, not snapped to ticks).
    equal_aspect: bool,
}

/// The tick labels of a panel: `(x of the x-axis labels, y of the y-axis labels)`, the
/// y-axis ones moved back from their baseline (4 px below the tick line).
fn ticks(chunk: &str) -> (Vec<f64>, Vec<f64>) {
    let (mut xs, mut ys) = (Vec::new(), Vec::new());
    for t in chunk.split("<text class=\"tick\"").skip(1) {
        if attr(t, "text-anchor") == Some("end") {
            ys.push(num(t, "y") - 4.0);
        } else {
            xs.push(num(t, "x"));
        }
    }
    (xs, ys)
}

fn attr<'a>(text: &'a str, name: &str) -> Option<&'a str> {
    let i = text.find(&format!(" {name}=\""))? + name.len() + 3;
    text[i..].split('"').next()
}

fn num(text: &str, name: &str) -> f64 {
    attr(text, name)
        .unwrap_or_else(|| panic!("no {name} in {text}"))
        .parse()
        .unwrap()
}

/// The leftmost x coordinate of the elements in `group`.
fn leftmost(group: &str) -> f64 {
    let mut xs = Vec::new();
    for name in ["x", "x1", "cx"] {
        let pat = format!(" {name}=\"");
        for (i, _) in group.match_indices(&pat) {
            let v: f64 = group[i + pat.len()..]
                .split('"')
                .next()
                .unwrap()
                .parse()
                .unwrap();
            xs.push(v);
        }
    }
    for key in ["points=\"", "d=\"M"] {
        for (i, _) in group.match_indices(key) {
            let first = group[i + key.len()..].split(',').next().unwrap();
            xs.push(first.parse().unwrap());
        }
    }
    xs.into_iter().fold(f64::INFINITY, f64::min)
}

fn panels(svg: &str) -> Vec<Panel> {
    svg.split("<g class=\"panel\"")
        .skip(1)
        .map(|chunk| {
            let area_at = chunk.find("class=\"plot-area\"").expect("a plot area");
            let area_tag = &chunk[area_at..chunk[area_at..].find("/>").unwrap() + area_at];
            let area = [
                num(area_tag, "x"),
                num(area_tag, "y"),
                num(area_tag, "width"),
                num(area_tag, "height"),
            ];
            let groups = |class: &str| -> Vec<(String, String, &str)> {
                chunk
                    .split(&format!("<g class=\"{class}\""))
                    .skip(1)
                    .map(|g| {
                        let end = g.find("</g>").unwrap();
                        (
                            attr(g, "data-label").unwrap().to_string(),
                            attr(g, "stroke").unwrap().to_string(),
                            &g[..end],
                        )
                    })
                    .collect()
            };
            Panel {
                title: attr(chunk, "data-title").unwrap().to_string(),
                area,
                layers: groups("layer")
                    .into_iter()
                    .map(|(l, c, g)| {
                        let drawn = ["<polyline", "<circle", "<rect", "<polygon", "<path"]
                            .iter()
                            .map(|t| g.matches(t).count())
                            .sum();
                        (l, c, drawn)
                    })
                    .collect(),
                legend: groups("legend-entry")
                    .into_iter()
                    .map(|(l, c, g)| (l, c, leftmost(g)))
                    .collect(),
                ticks: ticks(chunk),
                equal_aspect: chunk[..chunk.find('>').unwrap()].contains("data-aspect=\"equal\""),
            }
        })
        .collect()
}

/// Whether both ends of the axis from `lo` to `hi` (px) carry a tick label at `at`.
fn ends_labelled(at: &[f64], lo: f64, hi: f64) -> bool {
    let has = |v: f64| at.iter().any(|a| (a - v).abs() < 0.2);
    has(lo) && has(hi)
}

/// Both axes (one of an equal-aspect panel) are labelled at both ends.
fn check_axis_ends(at: &str, p: &Panel) {
    let [x, y, w, h] = p.area;
    let x_ok = ends_labelled(&p.ticks.0, x, x + w);
    let y_ok = ends_labelled(&p.ticks.1, y, y + h);
    let ok = if p.equal_aspect {
        x_ok || y_ok
    } else {
        x_ok && y_ok
    };
    assert!(
        ok,
        "{at}: an axis end without a tick label (x ticks {:?} on {x}..{}, y ticks {:?} on \
         {y}..{})",
        p.ticks.0,
        x + w,
        p.ticks.1,
        y + h
    );
}

/// The structural checks of every panel of `svg`; returns the panels.
fn check(name: &str, svg: &str) -> Vec<Panel> {
    let ps = panels(svg);
    assert!(!ps.is_empty(), "{name}: no panel");
    for p in &ps {
        let at = format!("{name}, panel {:?}", p.title);
        check_axis_ends(&at, p);
        let labels: Vec<&str> = p.layers.iter().map(|l| l.0.as_str()).collect();
        let entries: Vec<&str> = p.legend.iter().map(|l| l.0.as_str()).collect();
        assert_eq!(labels, entries, "{at}: one legend entry per drawn object");
        let unique: std::collections::BTreeSet<&str> = labels.iter().copied().collect();
        assert_eq!(
            unique.len(),
            labels.len(),
            "{at}: a label twice: {labels:?}"
        );
        let colours: std::collections::BTreeSet<&str> =
            p.layers.iter().map(|l| l.1.as_str()).collect();
        assert_eq!(
            colours.len(),
            p.layers.len(),
            "{at}: colours shared: {:?}",
            p.layers
        );
        for ((label, colour, drawn), (_, legend_colour, x)) in p.layers.iter().zip(&p.legend) {
            assert!(*drawn > 0, "{at}: {label} draws nothing");
            assert_eq!(colour, legend_colour, "{at}: {label}");
            let right = p.area[0] + p.area[2];
            assert!(
                *x > right,
                "{at}: legend entry {label} at x = {x} inside the plot area (right edge {right})"
            );
        }
    }
    ps
}

fn has_layer(ps: &[Panel], panel: &str, label: &str) -> bool {
    ps.iter()
        .any(|p| p.title == panel && p.layers.iter().any(|l| l.0.starts_with(label)))
}

fn plot(args: &[&str]) -> String {
    let dir = tempfile::tempdir().unwrap();
    let file = dir.path().join("f.svg");
    let out = common::bin()
        .args(args)
        .arg("--plot")
        .arg(&file)
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{args:?}: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    std::fs::read_to_string(&file).unwrap()
}

fn scenario(name: &str) -> String {
    common::scenario_path(name).display().to_string()
}

#[test]
fn mission_figures_have_their_legends_outside_and_every_object_in_them() {
    let s = plot(&["guide", &scenario("fig5_37_two_obstacles.toml")]);
    let ps = check("guide obstacles", &s);
    for label in [
        "path",
        "route",
        "start",
        "waypoint",
        "acceptance circle",
        "miss circle",
        // Each obstacle its own entry (the circular rock, the polygonal reef with its depths).
        "obstacle rock",
        "obstacle reef, z 2-30 m",
    ] {
        assert!(has_layer(&ps, "Top view", label), "{label}");
    }
    for title in ["Depth", "Body speeds", "Heading", "Yaw rate", "Thrusts"] {
        assert!(ps.iter().any(|p| p.title == title), "{title}");
    }
    let s = plot(&["guide", &scenario("fig5_20_map1.toml"), "--method", "oc"]);
    let ps = check("guide oc", &s);
    assert!(has_layer(&ps, "Top view", "OC entry start"));
    let s = plot(&[
        "guide",
        &scenario("fig5_4_yaw_final_values.toml"),
        "--nav",
        "ekf",
    ]);
    assert!(s.contains("(EKF navigation)"));
    let ps = check("guide ekf", &s);
    assert!(has_layer(&ps, "Top view", "EKF estimate") && has_layer(&ps, "Heading", "psi EKF"));
    assert!(has_layer(
        &ps,
        "Position estimation error (true - EKF)",
        "+-3 sigma x"
    ));
}

#[test]
fn compare_and_solve_figures_too() {
    let s = plot(&["compare", &scenario("fig5_4_yaw_final_values.toml")]);
    let ps = check("compare", &s);
    assert!(has_layer(&ps, "Energy", "WPG-LOS") && has_layer(&ps, "Energy", "WPG-OC"));
    // Every method flies through the obstacles, which are drawn with them.
    let s = plot(&["compare", &scenario("fig5_37_two_obstacles.toml")]);
    let ps = check("compare obstacles", &s);
    for label in ["obstacle rock", "obstacle reef, z 2-30 m", "WPG-OC"] {
        assert!(has_layer(&ps, "Top view", label), "{label}");
    }
    // With --bound the top view draws each run's bound, round the rock as it goes.
    let s = plot(&[
        "compare",
        &scenario("fig5_36_one_obstacle.toml"),
        "--methods",
        "los,oc",
        "--bound",
    ]);
    let ps = check("compare bound", &s);
    for label in ["bound in LOS's", "bound in OC's", "obstacle"] {
        assert!(has_layer(&ps, "Top view", label), "{label}");
    }
    let s = plot(&["solve", "--from", "0,0,0,0.3,0,0", "--to", "8,2,1,0.3,10,0"]);
    let ps = check("solve 3d", &s);
    assert!(has_layer(&ps, "Path", "target") && has_layer(&ps, "Path", "tolerance"));
    assert!(has_layer(&ps, "Depth", "target z_f") && has_layer(&ps, "Heave speed", "SCP optimum"));
}

#[test]
fn the_structure_check_catches_a_legend_on_the_data() {
    // The same check on a panel whose legend entry is drawn inside the plot area fails.
    let mut p = rov_oc::report::svg::Panel::new("t", "x (m)", "y (m)");
    p.add(rov_oc::report::svg::Series::line(
        "a",
        vec![0.0, 1.0],
        vec![0.0, 1.0],
    ));
    let mut f = rov_oc::report::svg::Figure::new("t", 1);
    f.add(p);
    let good = f.render();
    check("good", &good);
    let x = attr(good.split("legend-entry").nth(1).unwrap(), "x1")
        .unwrap()
        .to_string();
    let bad = good.replace(&format!("x1=\"{x}\""), "x1=\"100.0\"");
    assert!(std::panic::catch_unwind(|| check("bad", &bad)).is_err());
}
