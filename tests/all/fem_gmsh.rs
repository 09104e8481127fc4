//! `[bridge] type = "mesh"`: a Gmsh MSH 4.1 file (written here, with sparse
//! node tags and clockwise quadrangles starting at other corners) of the
//! same girder bridge the generator builds gives the same frequencies, and
//! runs through the config with a car.

use crate::common;

use std::fmt::Write;
use vbi::model::bridge::fem::{
    girder_bridge, mesh_from_msh, FemModel, FrameGroup, FrameSection, GirderLayout, MshGroups,
    ShellSection,
};

const DECK: ShellSection = ShellSection {
    e: 3.4e10,
    nu: 0.2,
    thickness: 0.25,
    density: 2500.0,
};
const GIRDER: FrameSection = FrameSection {
    e: 2.1e11,
    g: 8.1e10,
    area: 0.08,
    iy: 0.03,
    iz: 0.002,
    j: 4e-5,
    density: 7850.0,
};
const NX: usize = 10;
const NY: usize = 4;
const L: f64 = 30.0;
const B: f64 = 8.0;

/// The MSH 4.1 text of the 30 × 8 m deck (10 × 4 quads) with girder lines at
/// y = ±2 m and bearing points at their ends. Node tag = 10 (node + 1).
fn msh_text() -> String {
    let cols = NX + 1;
    let tag = |n: usize| 10 * (n + 1);
    let node = |ix: usize, iy: usize| iy * cols + ix;
    let mut s = String::new();
    s.push_str("$MeshFormat\n4.1 0 8\n$EndMeshFormat\n");
    s.push_str("$PhysicalNames\n4\n2 1 \"deck\"\n1 2 \"girders\"\n0 3 \"bearings\"\n0 4 \"fixed\"\n$EndPhysicalNames\n");
    s.push_str("$Entities\n4 2 1 0\n");
    let bearings = [(0, 1), (0, 3), (NX, 1), (NX, 3)];
    for (p, &(ix, iy)) in bearings.iter().enumerate() {
        let (x, y) = (
            L * ix as f64 / NX as f64,
            -0.5 * B + B * iy as f64 / NY as f64,
        );
        let phys = if ix == 0 { "2 3 4" } else { "1 3" };
        writeln!(s, "{} {x} {y} 0 {phys}", p + 1).unwrap();
    }
    for (c, y) in [(1, -2.0), (2, 2.0)] {
        writeln!(s, "{c} 0 {y} 0 {L} {y} 0 1 2 0").unwrap();
    }
    writeln!(s, "1 0 {} 0 {L} {} 0 1 1 0", -0.5 * B, 0.5 * B).unwrap();
    s.push_str("$EndEntities\n");
    let n = cols * (NY + 1);
    writeln!(s, "$Nodes\n1 {n} {} {}\n2 1 0 {n}", tag(0), tag(n - 1)).unwrap();
    for i in 0..n {
        writeln!(s, "{}", tag(i)).unwrap();
    }
    for iy in 0..=NY {
        for ix in 0..cols {
            let (x, y) = (
                L * ix as f64 / NX as f64,
                -0.5 * B + B * iy as f64 / NY as f64,
            );
            writeln!(s, "{x} {y} 0").unwrap();
        }
    }
    s.push_str("$EndNodes\n");
    let quads = NX * NY;
    let total = quads + 2 * NX + 4;
    writeln!(s, "$Elements\n{} {total} 1 {total}", 3 + 4).unwrap();
    writeln!(s, "2 1 3 {quads}").unwrap();
    let mut e = 1;
    for iy in 0..NY {
        for ix in 0..NX {
            // Clockwise from above, starting at the corner (ix, iy + 1).
            let q = [
                node(ix, iy + 1),
                node(ix + 1, iy + 1),
                node(ix + 1, iy),
                node(ix, iy),
            ];
            writeln!(
                s,
                "{e} {} {} {} {}",
                tag(q[0]),
                tag(q[1]),
                tag(q[2]),
                tag(q[3])
            )
            .unwrap();
            e += 1;
        }
    }
    for (c, iy) in [(1, 1), (2, 3)] {
        writeln!(s, "1 {c} 1 {NX}").unwrap();
        for ix in 0..NX {
            writeln!(s, "{e} {} {}", tag(node(ix, iy)), tag(node(ix + 1, iy))).unwrap();
            e += 1;
        }
    }
    for (p, &(ix, iy)) in bearings.iter().enumerate() {
        writeln!(s, "0 {} 15 1\n{e} {}", p + 1, tag(node(ix, iy))).unwrap();
        e += 1;
    }
    s.push_str("$EndElements\n");
    s
}

fn groups() -> MshGroups {
    MshGroups {
        shells: vec![("deck".into(), DECK)],
        frames: vec![(
            "2".into(), // by tag: the "girders" group
            FrameGroup {
                section: GIRDER,
                offsets: [[0.0, 0.0, -1.0]; 2],
                up: [0.0, 0.0, 1.0],
            },
        )],
        supports: vec![("bearings".into(), vec![1, 2]), ("fixed".into(), vec![0])],
    }
}

#[test]
fn msh_file_gives_the_generators_model() {
    let text = msh_text();
    let mesh = mesh_from_msh(text.as_bytes(), &groups()).unwrap();
    let model = FemModel::new(mesh).unwrap();
    let deck = vbi::model::bridge::fem::FemDeck::new(&model, 0.0).unwrap();
    assert_eq!(deck.element_count(), NX * NY, "every quad is a deck shell");
    let generated = girder_bridge(&GirderLayout {
        spans: vec![L],
        width: B,
        elements_per_span: NX,
        elements_y: NY,
        deck: DECK,
        girders_y: vec![-2.0, 2.0],
        girder: GIRDER,
        offset: 1.0,
    })
    .unwrap();
    assert_eq!(model.free_dof_count(), generated.model.free_dof_count());
    let (fa, fb) = (
        model.modes(8).unwrap().frequencies_hz(),
        generated.model.modes(8).unwrap().frequencies_hz(),
    );
    println!("from .msh: {fa:.6?}\ngenerator: {fb:.6?}");
    // The same matrices in another dof order: equal to eigensolver rounding.
    for (a, b) in fa.iter().zip(&fb) {
        assert!((a - b).abs() < 1e-9 * b, "{a} vs {b}");
    }
    // A group the file lacks is an error naming it.
    let mut bad = groups();
    bad.supports.push(("abutment".into(), vec![2]));
    let err = mesh_from_msh(text.as_bytes(), &bad)
        .unwrap_err()
        .to_string();
    assert!(err.contains("abutment"), "{err}");
}

#[test]
fn mesh_config_runs_a_car() {
    let dir = common::scratch("fem_gmsh_config");
    std::fs::write(dir.join("bridge.msh"), msh_text()).unwrap();
    let toml = r#"
[bridge]
type = "mesh"
file = "bridge.msh"
modes = 10
shells.deck = { thickness = 0.25, E = 3.4e10, nu = 0.2, rho = 2500.0 }
frames.girders = { E = 2.1e11, G = 8.1e10, A = 0.08, Iy = 0.03, Iz = 0.002, J = 4e-5, rho = 7850.0, offset = [0.0, 0.0, -1.0] }
supports = { bearings = ["v", "w"], fixed = ["u"] }

[[vehicles]]
type = "moving-force"
load = 1.0e5
speed = 20.0
lane = -2.0
"#;
    let path = common::write_config(&dir, "mesh.toml", toml);
    let loaded = vbi::config::load(&path, &[]).unwrap();
    let sc = vbi::config::build_scenario(&loaded).unwrap();
    assert_eq!(sc.model.probe.x, 15.0);
    let peaks = vbi::run::midspan_history(&sc).unwrap().peaks;
    println!(
        "mesh config: {} modes, f1 = {:.4} Hz, max |w| {:.4} mm (static {:.4} mm), impact {:.4}",
        sc.model.bridge_frequencies_hz.len(),
        sc.model.bridge_frequencies_hz[0],
        1e3 * peaks.max_dynamic,
        1e3 * peaks.max_static,
        peaks.impact_factor()
    );
    assert!(peaks.max_static > 0.0 && peaks.impact_factor().is_finite());
    // A misspelt dof is named.
    let bad = common::write_config(&dir, "bad.toml", &toml.replace("\"u\"]", "\"ux\"]"));
    let loaded = vbi::config::load(&bad, &[]).unwrap();
    let err = match vbi::config::build_model(&loaded) {
        Ok(_) => panic!("accepted"),
        Err(e) => e.to_string(),
    };
    assert!(
        err.contains("bridge.supports.fixed") && err.contains("ux"),
        "{err}"
    );
}

/// The shipped example (configs/girder-30m-mesh.toml + girder-30m.msh) is
/// this test's mesh, byte for byte, and runs.
#[test]
fn the_shipped_msh_example_is_this_mesh_and_runs() {
    let shipped = std::fs::read_to_string(common::config_path("girder-30m.msh")).unwrap();
    assert_eq!(
        shipped,
        msh_text(),
        "regenerate configs/girder-30m.msh from msh_text()"
    );
    let (_, sc) = common::scenario("girder-30m-mesh.toml", &[]);
    let model = FemModel::new(mesh_from_msh(shipped.as_bytes(), &groups()).unwrap()).unwrap();
    let want = model.modes(10).unwrap().frequencies_hz();
    for (a, b) in sc.model.bridge_frequencies_hz.iter().zip(&want) {
        assert!((a - b).abs() <= 1e-12 * b, "{a} vs {b}");
    }
    let peaks = vbi::run::midspan_history(&sc).unwrap().peaks;
    assert!(peaks.max_static > 0.0 && peaks.impact_factor().is_finite());
}
