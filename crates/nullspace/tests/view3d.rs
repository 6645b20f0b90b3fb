//! Issue 15 §1: the shapes a viewer draws — URDF `<visual>`/`<collision>` parsing, mesh files
//! (STL binary and ASCII, OBJ, hostile inputs), `package://` resolution and decimation.

use nullspace::io::mesh::{self, Mesh};
use nullspace::model::visual::Geometry;
use std::path::{Path, PathBuf};

fn data(rel: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/data")
        .join(rel)
}

fn scratch(tag: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("ns-view3d-{tag}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

const SHAPES: &str = r#"<robot name="shapes">
  <material name="steel"><color rgba="0.5 0.5 0.6 1"/></material>
  <link name="base">
    <visual><origin xyz="0 0 0.05" rpy="0 0 1.5"/><geometry><box size="0.2 0.3 0.1"/></geometry><material name="steel"/></visual>
    <visual><geometry><mesh filename="package://shapes/meshes/base.stl" scale="0.001 0.001 0.001"/></geometry></visual>
    <collision><geometry><cylinder radius="0.1" length="0.1"/></geometry></collision>
  </link>
  <link name="arm">
    <visual><origin xyz="0 0 0.2"/><geometry><cylinder radius="0.04" length="0.4"/></geometry>
      <material name="inline"><color rgba="1 0 0 1"/></material></visual>
    <visual><geometry><sphere radius="0.05"/></geometry></visual>
    <visual><geometry><box size="1 2"/></geometry></visual>
    <visual><geometry><capsule radius="1" length="2"/></geometry></visual>
    <collision><geometry><mesh/></geometry></collision>
  </link>
  <joint name="j" type="revolute"><parent link="base"/><child link="arm"/><axis xyz="0 0 1"/>
    <limit lower="-1" upper="1" effort="1" velocity="1"/></joint>
</robot>"#;

#[test]
fn urdf_visuals_are_read_with_origin_geometry_scale_and_colour() {
    let loaded = nullspace::io::urdf::parse(SHAPES, "shapes.urdf").unwrap();
    let links = &loaded.description.links;
    let base = &links[0];
    assert_eq!(base.visuals.len(), 2);
    assert_eq!(base.visuals[0].xyz, [0.0, 0.0, 0.05]);
    assert_eq!(base.visuals[0].rpy, [0.0, 0.0, 1.5]);
    assert_eq!(
        base.visuals[0].geometry,
        Geometry::Box {
            size: [0.2, 0.3, 0.1]
        }
    );
    assert_eq!(
        base.visuals[0].color,
        Some([0.5, 0.5, 0.6, 1.0]),
        "robot-level material"
    );
    assert_eq!(
        base.visuals[1].geometry,
        Geometry::Mesh {
            filename: "package://shapes/meshes/base.stl".into(),
            scale: [0.001; 3]
        }
    );
    assert_eq!(
        base.collisions[0].geometry,
        Geometry::Cylinder {
            radius: 0.1,
            length: 0.1
        }
    );
    let arm = &links[1];
    // the malformed box (two sizes) and the unknown <capsule> are left out, with notes
    assert_eq!(arm.visuals.len(), 2, "{:?}", arm.visuals);
    assert_eq!(
        arm.visuals[0].color,
        Some([1.0, 0.0, 0.0, 1.0]),
        "inline material"
    );
    assert_eq!(arm.visuals[1].geometry, Geometry::Sphere { radius: 0.05 });
    assert!(
        arm.collisions.is_empty(),
        "a <mesh> without filename is left out"
    );
    let left_out: Vec<&String> = loaded
        .notes
        .iter()
        .filter(|n| n.contains("left out of the 3-D view"))
        .collect();
    assert_eq!(left_out.len(), 3, "{:?}", loaded.notes);
    assert!(
        left_out.iter().any(|n| n.contains("link 'arm' <visual>")
            && n.contains("size=\"1 2\"")
            && n.contains("shapes.urdf:")),
        "the note names the link, the attribute and the line: {left_out:?}"
    );
    assert!(
        left_out
            .iter()
            .any(|n| n.contains("unknown geometry <capsule>"))
    );
    // the shapes change nothing of the model, and ride along on it
    let model = loaded.build().unwrap();
    assert_eq!(model.nq(), 1);
    assert_eq!(model.description().links[1].visuals.len(), 2);
}

#[test]
fn visuals_survive_the_toml_round_trip() {
    let model = nullspace::io::urdf::parse(SHAPES, "shapes.urdf")
        .unwrap()
        .build()
        .unwrap();
    let text = nullspace::io::toml::model_to_string(&model).unwrap();
    assert!(text.contains("type = \"cylinder\""), "{text}");
    let again = nullspace::io::toml::parse(&text, "shapes.toml").unwrap();
    for (a, b) in again.links.iter().zip(&model.description().links) {
        assert_eq!((&a.visuals, &a.collisions), (&b.visuals, &b.collisions));
    }
    assert_eq!(again.links.len(), 2);
}

#[test]
fn the_test_panda_has_primitive_visuals_on_every_link_with_geometry() {
    let text = std::fs::read_to_string(data("view3d/panda_primitives.urdf")).unwrap();
    let d = nullspace::io::urdf::parse(&text, "panda_primitives.urdf")
        .unwrap()
        .description;
    let kinds: Vec<&str> = d
        .links
        .iter()
        .flat_map(|l| &l.visuals)
        .map(|v| v.geometry.kind())
        .collect();
    assert_eq!(kinds.len(), 11);
    for k in ["box", "cylinder", "sphere"] {
        assert!(kinds.contains(&k), "{kinds:?}");
    }
    assert!(!kinds.contains(&"mesh"));
}

/// A binary STL of these triangles.
fn binary_stl(tris: &[[[f32; 3]; 3]]) -> Vec<u8> {
    let mut b = vec![0u8; 80];
    b.extend((tris.len() as u32).to_le_bytes());
    for t in tris {
        b.extend([0u8; 12]);
        for v in t {
            for x in v {
                b.extend(x.to_le_bytes());
            }
        }
        b.extend([0u8; 2]);
    }
    b
}

/// The 12 triangles of a unit cube.
fn cube() -> Vec<[[f32; 3]; 3]> {
    let v = |i: u8| [(i & 1) as f32, ((i >> 1) & 1) as f32, ((i >> 2) & 1) as f32];
    let faces = [
        [0, 2, 3, 1],
        [4, 5, 7, 6],
        [0, 1, 5, 4],
        [2, 6, 7, 3],
        [0, 4, 6, 2],
        [1, 3, 7, 5],
    ];
    faces
        .iter()
        .flat_map(|f| [[v(f[0]), v(f[1]), v(f[2])], [v(f[0]), v(f[2]), v(f[3])]])
        .collect()
}

#[test]
fn stl_binary_and_ascii_read_the_same_cube() {
    let bin = mesh::parse_stl(&binary_stl(&cube()), "cube.stl").unwrap();
    assert_eq!((bin.vertices.len(), bin.triangles.len()), (8, 12), "welded");
    // a binary STL whose header starts with "solid" is still binary (its size says so)
    let mut tricky = binary_stl(&cube());
    tricky[..5].copy_from_slice(b"solid");
    assert_eq!(mesh::parse_stl(&tricky, "tricky.stl").unwrap(), bin);
    let mut ascii = String::from("solid cube\n");
    for t in cube() {
        ascii.push_str("  facet normal 0 0 0\n    outer loop\n");
        for v in t {
            ascii.push_str(&format!("      vertex {} {} {}\n", v[0], v[1], v[2]));
        }
        ascii.push_str("    endloop\n  endfacet\n");
    }
    ascii.push_str("endsolid cube\n");
    let a = mesh::parse_stl(ascii.as_bytes(), "cube_ascii.stl").unwrap();
    assert_eq!(a, bin);
    assert_eq!(a.bounds(), Some(([0.0; 3], [1.0; 3])));
}

#[test]
fn hostile_stl_and_obj_are_errors_not_panics() {
    let good = binary_stl(&cube());
    // truncated: the declared count no longer matches the size
    let e = mesh::parse_stl(&good[..good.len() - 7], "cut.stl").unwrap_err();
    assert!(
        e.to_string().contains("cut.stl") && e.to_string().contains("12 triangles"),
        "{e}"
    );
    // a huge count in a small file: refused before anything is allocated for it
    let mut huge = good.clone();
    huge[80..84].copy_from_slice(&u32::MAX.to_le_bytes());
    assert!(mesh::parse_stl(&huge, "huge.stl").is_err());
    // a count that matches but is over the limit: refused by the limit
    let n = mesh::MAX_TRIANGLES as u32 + 1;
    let mut over = vec![0u8; 84 + 50 * n as usize];
    over[80..84].copy_from_slice(&n.to_le_bytes());
    let e = mesh::parse_stl(&over, "over.stl").unwrap_err();
    assert!(e.to_string().contains("more than"), "{e}");
    // NaN coordinates
    let mut nan = good.clone();
    nan[84 + 12..84 + 16].copy_from_slice(&f32::NAN.to_le_bytes());
    assert!(
        mesh::parse_stl(&nan, "nan.stl")
            .unwrap_err()
            .to_string()
            .contains("not finite")
    );
    for (text, what) in [
        ("", "too short"),
        (
            "solid x\nfacet\nouter loop\nvertex 0 0 0\nvertex 1 0 0\n",
            "not closed",
        ),
        ("solid x\nfacet\nvertex 0 0\nendfacet\n", ":3"),
        (
            "solid x\nfacet\nvertex 0 0 0\nendfacet\n",
            "with 1 vertices",
        ),
        ("solid x\nendsolid x\n", "without facets"),
        ("solid x\nfacet\nvertex 0 0 inf\n", "finite"),
    ] {
        let e = mesh::parse_stl(text.as_bytes(), "bad.stl").unwrap_err();
        assert!(e.to_string().contains(what), "{text:?}: {e}");
    }
    for (text, what) in [
        ("v 0 0 0\nv 1 0 0\nf 1 2 9\n", "out of range"),
        ("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 -4\n", "out of range"),
        ("v 0 0\n", "expected v x y z"),
        ("v 0 0 0\nf 1 x 1\n", "not a number"),
        ("v 0 0 0\nv 1 0 0\nf 1 2\n", "a face with 2 vertices"),
        ("# nothing\n", "without faces"),
    ] {
        let e = mesh::parse_obj(text, "bad.obj").unwrap_err();
        assert!(
            e.to_string().contains(what) && e.to_string().contains("bad.obj"),
            "{text:?}: {e}"
        );
    }
    // random bytes never panic
    let mut rng = nullspace::rng::SplitMix64::new(7);
    for len in [0usize, 10, 84, 134, 1000] {
        let bytes: Vec<u8> = (0..len).map(|_| (rng.next_u64() & 0xff) as u8).collect();
        let _ = mesh::parse_stl(&bytes, "noise.stl");
        let _ = mesh::parse_obj(&String::from_utf8_lossy(&bytes), "noise.obj");
    }
}

#[test]
fn obj_faces_relative_indices_and_slashes() {
    let obj = "o q\nv 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nvt 0 0\nvn 0 0 1\nf 1/1/1 2/1/1 3/1/1\nf -4//1 -2//1 -1//1\n";
    let m = mesh::parse_obj(obj, "q.obj").unwrap();
    assert_eq!(m.triangles, vec![[0, 1, 2], [0, 2, 3]]);
}

#[test]
fn mesh_files_read_by_extension_and_resolved_ros_style() {
    let dir = scratch("resolve");
    let share = dir.join("share");
    std::fs::create_dir_all(share.join("robot_pkg/meshes")).unwrap();
    std::fs::write(share.join("robot_pkg/meshes/a.stl"), binary_stl(&cube())).unwrap();
    let flat = dir.join("flat");
    std::fs::create_dir_all(flat.join("meshes")).unwrap();
    std::fs::write(flat.join("meshes/b.STL"), binary_stl(&cube())).unwrap();
    let urdf_dir = dir.join("urdf");
    std::fs::create_dir_all(urdf_dir.join("parts")).unwrap();
    std::fs::write(
        urdf_dir.join("parts/c.obj"),
        "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n",
    )
    .unwrap();
    let paths = [dir.join("nothing-here"), share.clone(), flat.clone()];
    // DIR/pkg/path
    let a = mesh::resolve("package://robot_pkg/meshes/a.stl", None, &paths).unwrap();
    assert_eq!(a, share.join("robot_pkg/meshes/a.stl"));
    // DIR/path (the package folder itself given)
    let b = mesh::resolve("package://other_pkg/meshes/b.STL", None, &paths).unwrap();
    assert_eq!(b, flat.join("meshes/b.STL"));
    assert_eq!(
        mesh::read(&b).unwrap().triangles.len(),
        12,
        "extension in any case"
    );
    // relative to the URDF, and file://
    let c = mesh::resolve("parts/c.obj", Some(&urdf_dir), &[]).unwrap();
    assert_eq!(mesh::read(&c).unwrap().triangles.len(), 1);
    let abs = format!("file://{}", c.display());
    assert_eq!(
        mesh::resolve(&abs, Some(Path::new("/elsewhere")), &[]).unwrap(),
        c
    );
    // not found: every place looked at is named
    let e = mesh::resolve("package://robot_pkg/meshes/zz.stl", None, &paths).unwrap_err();
    let msg = e.to_string();
    assert!(
        msg.contains("not found") && msg.contains("nothing-here/robot_pkg/meshes/zz.stl"),
        "{msg}"
    );
    let e = mesh::resolve("package://robot_pkg/meshes/a.stl", None, &[]).unwrap_err();
    assert!(e.to_string().contains("no --package-path"), "{e}");
    // unsupported formats and unreadable files are errors naming them
    std::fs::write(dir.join("x.dae"), "<COLLADA/>").unwrap();
    assert!(
        mesh::read(&dir.join("x.dae"))
            .unwrap_err()
            .to_string()
            .contains(".dae")
    );
    assert!(mesh::read(&dir.join("missing.stl")).is_err());
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn decimation_meets_the_budget_and_keeps_the_shape() {
    // a sphere of 80 × 40 quads: 6 160 triangles
    let (nu, nv) = (80u32, 40u32);
    let mut vertices = Vec::new();
    for j in 0..=nv {
        for i in 0..nu {
            let (th, ph) = (
                std::f32::consts::PI * j as f32 / nv as f32,
                2.0 * std::f32::consts::PI * i as f32 / nu as f32,
            );
            vertices.push([th.sin() * ph.cos(), th.sin() * ph.sin(), th.cos()]);
        }
    }
    let id = |i: u32, j: u32| j * nu + i % nu;
    let mut triangles = Vec::new();
    for j in 0..nv {
        for i in 0..nu {
            if j > 0 {
                triangles.push([id(i, j), id(i + 1, j), id(i + 1, j + 1)]);
            }
            if j + 1 < nv {
                triangles.push([id(i, j), id(i + 1, j + 1), id(i, j + 1)]);
            }
        }
    }
    let m = Mesh {
        vertices,
        triangles,
    };
    let n = m.triangles.len();
    assert!(n > 6000);
    for budget in [2000, 500, 100] {
        let small = m.decimate(budget);
        assert!(
            small.triangles.len() <= budget,
            "{budget}: {}",
            small.triangles.len()
        );
        assert!(
            small.triangles.len() > budget / 5,
            "{budget}: {}",
            small.triangles.len()
        );
        // every vertex used, every index in range, the extent kept within a cell
        assert!(
            small
                .triangles
                .iter()
                .flatten()
                .all(|&i| (i as usize) < small.vertices.len())
        );
        let (lo, hi) = small.bounds().unwrap();
        for k in 0..3 {
            assert!(lo[k] < -0.7 && hi[k] > 0.7, "{budget}: {lo:?} {hi:?}");
        }
    }
    assert_eq!(m.decimate(n).triangles.len(), n, "within budget: unchanged");
}

/// A COLLADA document with one geometry `body` (inside `<mesh>`) instanced under `node`.
fn dae(asset: &str, body: &str, node: &str) -> String {
    format!(
        r##"<?xml version="1.0"?><COLLADA xmlns="http://www.collada.org/2005/11/COLLADASchema" version="1.4.1">
<asset>{asset}</asset>
<library_geometries><geometry id="g"><mesh>
  <source id="pos"><float_array id="pos-array" count="12">0 0 0 1 0 0 1 1 0 0 1 0</float_array>
    <technique_common><accessor source="#pos-array" count="4" stride="3"/></technique_common></source>
  <source id="nrm"><float_array id="nrm-array" count="3">0 0 1</float_array>
    <technique_common><accessor source="#nrm-array" count="1" stride="3"/></technique_common></source>
  <vertices id="v"><input semantic="POSITION" source="#pos"/></vertices>
  {body}
</mesh></geometry></library_geometries>
<library_visual_scenes><visual_scene id="s">{node}</visual_scene></library_visual_scenes>
<scene><instance_visual_scene url="#s"/></scene></COLLADA>"##
    )
}

#[test]
fn collada_triangles_polylists_nodes_units_and_up_axis() {
    // a quad as a polylist with normals interleaved (offset 1), in millimetres, moved up 2 m
    let quad = r##"<polylist count="1"><input semantic="VERTEX" source="#v" offset="0"/>
        <input semantic="NORMAL" source="#nrm" offset="1"/><vcount>4</vcount><p>0 0 1 0 2 0 3 0</p></polylist>"##;
    let node = r##"<node><translate>0 0 2000</translate><node><scale>2 2 2</scale><instance_geometry url="#g"/></node></node>"##;
    let m = mesh::parse_dae(
        &dae(
            r#"<unit meter="0.001"/><up_axis>Z_UP</up_axis>"#,
            quad,
            node,
        ),
        "quad.dae",
    )
    .unwrap();
    assert_eq!(m.triangles.len(), 2);
    let (lo, hi) = m.bounds().unwrap();
    assert_eq!((lo, hi), ([0.0, 0.0, 2.0], [0.002, 0.002, 2.0]));
    // Y_UP: the file's y becomes z; a <matrix> (row-major) places it
    let tris = r##"<triangles count="2"><input semantic="VERTEX" source="#v" offset="0"/><p>0 1 2 0 2 3</p></triangles>"##;
    let node = r##"<node><matrix>1 0 0 5  0 1 0 0  0 0 1 0  0 0 0 1</matrix><instance_geometry url="#g"/></node>"##;
    let m = mesh::parse_dae(&dae("<up_axis>Y_UP</up_axis>", tris, node), "y.dae").unwrap();
    let (lo, hi) = m.bounds().unwrap();
    assert_eq!((lo, hi), ([5.0, 0.0, 0.0], [6.0, 0.0, 1.0]), "y up → z up");
    // rotate 90° about z
    let node = r##"<node><rotate>0 0 1 90</rotate><instance_geometry url="#g"/></node>"##;
    let (lo, hi) = mesh::parse_dae(&dae("", tris, node), "r.dae")
        .unwrap()
        .bounds()
        .unwrap();
    assert!(
        (lo[0] + 1.0).abs() < 1e-6 && hi[0].abs() < 1e-6 && (hi[1] - 1.0).abs() < 1e-6,
        "{lo:?} {hi:?}"
    );
}

#[test]
fn hostile_collada_is_an_error_naming_file_and_line() {
    let node = r##"<node><instance_geometry url="#g"/></node>"##;
    for (body, node, what) in [
        (
            r##"<triangles count="1"><input semantic="VERTEX" source="#v" offset="0"/><p>0 1 9</p></triangles>"##,
            node,
            "index 9 out of range",
        ),
        (
            r##"<triangles count="1"><input semantic="VERTEX" source="#v" offset="0"/><p>0 1 x</p></triangles>"##,
            node,
            "'x' is not a number",
        ),
        (
            r##"<triangles count="1"><input semantic="VERTEX" source="#nowhere" offset="0"/><p>0 1 2</p></triangles>"##,
            node,
            "names no element",
        ),
        (
            r##"<triangles count="1"><p>0 1 2</p></triangles>"##,
            node,
            "without a VERTEX input",
        ),
        (
            r##"<polylist count="2"><input semantic="VERTEX" source="#v" offset="0"/><vcount>3 999999</vcount><p>0 1 2</p></polylist>"##,
            node,
            "shorter than its counts",
        ),
        (
            r##"<triangles count="1"><input semantic="VERTEX" source="#v" offset="0"/><p>0 1 2</p></triangles>"##,
            r##"<node><instance_geometry url="#missing"/></node>"##,
            "names no element",
        ),
        (
            r##"<lines count="1"><input semantic="VERTEX" source="#v" offset="0"/><p>0 1</p></lines>"##,
            node,
            "without triangles",
        ),
    ] {
        let e = mesh::parse_dae(&dae("", body, node), "bad.dae")
            .unwrap_err()
            .to_string();
        assert!(e.contains(what) && e.starts_with("bad.dae"), "{what}: {e}");
    }
    assert!(
        mesh::parse_dae("<COLLADA><unclosed>", "x.dae")
            .unwrap_err()
            .to_string()
            .contains("malformed XML")
    );
    // nodes nested without end are cut at a depth
    let deep = format!(
        "{}<instance_geometry url=\"#g\"/>{}",
        "<node>".repeat(80),
        "</node>".repeat(80)
    );
    let body = r##"<triangles count="1"><input semantic="VERTEX" source="#v" offset="0"/><p>0 1 2</p></triangles>"##;
    assert!(
        mesh::parse_dae(&dae("", body, &deep), "deep.dae")
            .unwrap_err()
            .to_string()
            .contains("deep")
    );
}
