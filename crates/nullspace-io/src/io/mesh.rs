//! Triangle meshes for viewers: STL (binary and ASCII), Wavefront OBJ and COLLADA (`.dae`,
//! geometry only: [`parse_dae`]), the resolution of
//! a URDF mesh file name (`package://pkg/path`, `file://path`, a path relative to the URDF),
//! and decimation to a triangle budget. Nothing here is used by the kinematics or the
//! dynamics.
//!
//! Reading is bounded and never panics: a file larger than [`MAX_FILE_BYTES`] or with more
//! than [`MAX_TRIANGLES`] triangles is refused, a binary STL whose declared triangle count
//! does not match its size is refused (truncated or hostile), and a non-finite coordinate
//! or an OBJ face index out of range is an error naming the file and the line.
//!
//! Binary STL: an 80-byte header, a little-endian `u32` triangle count n, then n records of
//! 50 bytes (normal, three vertices as `f32` triples, a `u16` attribute): the file is binary
//! exactly when its size is `84 + 50 n`, otherwise it is read as ASCII (`facet normal …
//! outer loop vertex x y z … endloop endfacet`). OBJ: `v x y z` and `f i j k …` lines
//! (1-based indices, negative ones relative to the end, `i/t/n` forms; polygons are split
//! into fans); everything else is skipped.
//!
//! Decimation ([`Mesh::decimate`]) is vertex clustering (Rossignac & Borrel, "Multi-resolution
//! 3D approximations for rendering complex scenes", 1993): the vertices are merged per cell
//! of a uniform grid over the bounding box, at their mean, triangles that collapse are
//! dropped; the finest grid (of at most 1024 cells per side) whose result fits the budget is
//! kept. It preserves the silhouette at the grid's resolution, which is what a viewer needs.
//!
//! # Examples
//!
//! ```
//! use nullspace::io::mesh;
//! let stl = "solid t\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 1 0 0\nvertex 0 1 0\nendloop\nendfacet\nendsolid t\n";
//! let m = mesh::parse_stl(stl.as_bytes(), "t.stl").unwrap();
//! assert_eq!((m.vertices.len(), m.triangles.len()), (3, 1));
//! ```

use crate::error::Location;
use crate::{Error, Result};
use std::collections::HashMap;
use std::path::{Path, PathBuf};

/// The largest mesh file read, bytes (64 MiB).
///
/// ```
/// assert_eq!(nullspace::io::mesh::MAX_FILE_BYTES, 64 * 1024 * 1024);
/// ```
pub const MAX_FILE_BYTES: u64 = 64 << 20;

/// The most triangles a mesh file may have (2 million).
///
/// ```
/// use nullspace::io::mesh::{parse_stl, MAX_TRIANGLES};
/// let n = MAX_TRIANGLES as u32 + 1;
/// let mut over = vec![0u8; 84 + 50 * n as usize];
/// over[80..84].copy_from_slice(&n.to_le_bytes());
/// assert!(parse_stl(&over, "big.stl").unwrap_err().to_string().contains("more than"));
/// ```
pub const MAX_TRIANGLES: usize = 2_000_000;

/// An indexed triangle mesh, in the units of its file.
///
/// # Examples
///
/// ```
/// let m = nullspace::io::mesh::Mesh { vertices: vec![[0.0; 3], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]], triangles: vec![[0, 1, 2]] };
/// assert_eq!(m.bounds(), Some(([0.0; 3], [1.0, 1.0, 0.0])));
/// ```
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Mesh {
    /// Vertex positions.
    pub vertices: Vec<[f32; 3]>,
    /// Triangles: indices into `vertices`, counter-clockwise seen from outside.
    pub triangles: Vec<[u32; 3]>,
}

fn parse_error(source: &str, line: Option<usize>, message: String) -> Error {
    Error::Parse {
        location: Location {
            source: source.to_string(),
            line,
            column: None,
        },
        message,
    }
}

/// Builds an indexed mesh from triangle soup, merging vertices with identical coordinates.
#[derive(Default)]
struct Welder {
    mesh: Mesh,
    index: HashMap<[u32; 3], u32>,
}

impl Welder {
    fn vertex(&mut self, p: [f32; 3]) -> u32 {
        // +0.0 and −0.0 are the same point
        let key = p.map(|x| (x + 0.0).to_bits());
        let next = self.mesh.vertices.len() as u32;
        *self.index.entry(key).or_insert_with(|| {
            self.mesh.vertices.push(p);
            next
        })
    }

    fn triangle(&mut self, t: [[f32; 3]; 3]) {
        let ids = t.map(|p| self.vertex(p));
        if ids[0] != ids[1] && ids[1] != ids[2] && ids[0] != ids[2] {
            self.mesh.triangles.push(ids);
        }
    }
}

/// Parses an STL file, binary or ASCII (see the module docs for how they are told apart).
///
/// # Errors
///
/// [`Error::Parse`] naming `source` (and the line, for ASCII) for a truncated or oversized
/// file, a count that does not match, a non-finite coordinate or malformed text.
///
/// # Examples
///
/// ```
/// use nullspace::io::mesh::parse_stl;
/// let mut bin = vec![0u8; 80];
/// bin.extend(1u32.to_le_bytes());
/// for v in [[0f32; 3], [0.0; 3], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]] {
///     for x in v { bin.extend(x.to_le_bytes()); }
/// }
/// bin.extend([0, 0]);
/// assert_eq!(parse_stl(&bin, "one.stl").unwrap().triangles.len(), 1);
/// // a count of a billion triangles in a 134-byte file is refused, not allocated
/// bin[80..84].copy_from_slice(&1_000_000_000u32.to_le_bytes());
/// assert!(parse_stl(&bin, "hostile.stl").is_err());
/// ```
pub fn parse_stl(bytes: &[u8], source: &str) -> Result<Mesh> {
    if bytes.len() as u64 > MAX_FILE_BYTES {
        return Err(parse_error(
            source,
            None,
            format!(
                "{} bytes, more than the {MAX_FILE_BYTES} a mesh may have",
                bytes.len()
            ),
        ));
    }
    let declared = bytes
        .get(80..84)
        .and_then(|b| b.try_into().ok())
        .map(u32::from_le_bytes);
    let binary = declared.is_some_and(|n| 84 + 50 * n as u64 == bytes.len() as u64);
    let looks_ascii = bytes.trim_ascii_start().starts_with(b"solid");
    match (binary, declared) {
        (true, Some(n)) => parse_stl_binary(bytes, n as usize, source),
        _ if looks_ascii => parse_stl_ascii(bytes, source),
        (_, Some(n)) => Err(parse_error(
            source,
            None,
            format!(
                "binary STL declaring {n} triangles ({} bytes) but the file has {} bytes (truncated or not an STL)",
                84 + 50 * n as u64,
                bytes.len()
            ),
        )),
        (_, None) => Err(parse_error(
            source,
            None,
            format!("{} bytes: too short for an STL", bytes.len()),
        )),
    }
}

fn parse_stl_binary(bytes: &[u8], n: usize, source: &str) -> Result<Mesh> {
    if n > MAX_TRIANGLES {
        return Err(parse_error(
            source,
            None,
            format!("{n} triangles, more than the {MAX_TRIANGLES} a mesh may have"),
        ));
    }
    let mut w = Welder::default();
    for (k, record) in bytes.get(84..).unwrap_or(&[]).chunks_exact(50).enumerate() {
        let f = |i: usize| -> f32 {
            record
                .get(i * 4..i * 4 + 4)
                .and_then(|b| b.try_into().ok())
                .map_or(f32::NAN, f32::from_le_bytes)
        };
        let v = |c: usize| [f(3 + 3 * c), f(4 + 3 * c), f(5 + 3 * c)];
        let t = [v(0), v(1), v(2)];
        if t.iter().flatten().any(|x| !x.is_finite()) {
            return Err(parse_error(
                source,
                None,
                format!("triangle {k}: a coordinate is not finite"),
            ));
        }
        w.triangle(t);
    }
    Ok(w.mesh)
}

fn parse_stl_ascii(bytes: &[u8], source: &str) -> Result<Mesh> {
    let text = std::str::from_utf8(bytes)
        .map_err(|e| parse_error(source, None, format!("ASCII STL that is not UTF-8: {e}")))?;
    let mut w = Welder::default();
    let mut corners: Vec<[f32; 3]> = Vec::with_capacity(3);
    let mut count = 0usize;
    for (i, line) in text.lines().enumerate() {
        let mut words = line.split_whitespace();
        match words.next() {
            Some("vertex") => {
                let mut p = [0f32; 3];
                for x in p.iter_mut() {
                    *x = words
                        .next()
                        .and_then(|s| s.parse::<f32>().ok())
                        .filter(|x| x.is_finite())
                        .ok_or_else(|| {
                            parse_error(
                                source,
                                Some(i + 1),
                                format!("'{}': expected vertex x y z (finite)", line.trim()),
                            )
                        })?;
                }
                if corners.len() == 3 {
                    return Err(parse_error(
                        source,
                        Some(i + 1),
                        "more than 3 vertices in a facet".into(),
                    ));
                }
                corners.push(p);
            }
            Some("endfacet") => {
                let t: [[f32; 3]; 3] = corners.as_slice().try_into().map_err(|_| {
                    parse_error(
                        source,
                        Some(i + 1),
                        format!("a facet with {} vertices, expected 3", corners.len()),
                    )
                })?;
                corners.clear();
                count += 1;
                if count > MAX_TRIANGLES {
                    return Err(parse_error(
                        source,
                        Some(i + 1),
                        format!("more than the {MAX_TRIANGLES} triangles a mesh may have"),
                    ));
                }
                w.triangle(t);
            }
            _ => {}
        }
    }
    if !corners.is_empty() {
        return Err(parse_error(
            source,
            None,
            "the last facet is not closed (truncated file?)".into(),
        ));
    }
    if count == 0 {
        return Err(parse_error(
            source,
            None,
            "an ASCII STL without facets".into(),
        ));
    }
    Ok(w.mesh)
}

/// Parses a Wavefront OBJ file's vertices and faces (see the module docs).
///
/// # Errors
///
/// [`Error::Parse`] with the line for a malformed vertex, a face index out of range, or too
/// many triangles.
///
/// # Examples
///
/// ```
/// let obj = "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nf 1 2 3 4\n";
/// let m = nullspace::io::mesh::parse_obj(obj, "quad.obj").unwrap();
/// assert_eq!(m.triangles, vec![[0, 1, 2], [0, 2, 3]]);
/// assert!(nullspace::io::mesh::parse_obj("v 0 0 0\nf 1 2 3\n", "bad.obj").is_err());
/// ```
pub fn parse_obj(text: &str, source: &str) -> Result<Mesh> {
    let mut mesh = Mesh::default();
    for (i, line) in text.lines().enumerate() {
        let err = |m: String| parse_error(source, Some(i + 1), m);
        let mut words = line.split_whitespace();
        match words.next() {
            Some("v") => {
                let mut p = [0f32; 3];
                for x in p.iter_mut() {
                    *x = words
                        .next()
                        .and_then(|s| s.parse::<f32>().ok())
                        .filter(|x| x.is_finite())
                        .ok_or_else(|| err(format!("'{}': expected v x y z", line.trim())))?;
                }
                if mesh.vertices.len() >= u32::MAX as usize {
                    return Err(err("too many vertices".into()));
                }
                mesh.vertices.push(p);
            }
            Some("f") => {
                let n = mesh.vertices.len() as i64;
                let ids: Vec<u32> = words
                    .map(|w| {
                        let k: i64 = w
                            .split('/')
                            .next()
                            .and_then(|s| s.parse().ok())
                            .ok_or_else(|| err(format!("face index '{w}' is not a number")))?;
                        let k = if k < 0 { n + k } else { k - 1 };
                        if (0..n).contains(&k) {
                            Ok(k as u32)
                        } else {
                            Err(err(format!(
                                "face index '{w}' out of range (there are {n} vertices so far)"
                            )))
                        }
                    })
                    .collect::<Result<_>>()?;
                if ids.len() < 3 {
                    return Err(err(format!("a face with {} vertices", ids.len())));
                }
                for k in 1..ids.len() - 1 {
                    let t = [ids[0], ids[k], ids[k + 1]];
                    if t[0] != t[1] && t[1] != t[2] && t[0] != t[2] {
                        mesh.triangles.push(t);
                    }
                }
                if mesh.triangles.len() > MAX_TRIANGLES {
                    return Err(err(format!(
                        "more than the {MAX_TRIANGLES} triangles a mesh may have"
                    )));
                }
            }
            _ => {}
        }
    }
    if mesh.triangles.is_empty() {
        return Err(parse_error(
            source,
            None,
            "an OBJ file without faces".into(),
        ));
    }
    Ok(mesh)
}

/// Reads a mesh file by its extension (`.stl`, `.obj`, `.dae`, any case), at most
/// [`MAX_FILE_BYTES`].
///
/// # Errors
///
/// [`Error::Io`] for a file that cannot be read, [`Error::Unsupported`] for another
/// format, and the errors of [`parse_stl`], [`parse_obj`] and [`parse_dae`].
///
/// # Examples
///
/// ```
/// let e = nullspace::io::mesh::read(std::path::Path::new("robot/base.ply")).unwrap_err();
/// assert!(e.to_string().contains("ply"), "{e}");
/// ```
pub fn read(path: &Path) -> Result<Mesh> {
    let name = path.display().to_string();
    let ext = path
        .extension()
        .and_then(|e| e.to_str())
        .unwrap_or("")
        .to_ascii_lowercase();
    if !READ_FORMATS.contains(&ext.as_str()) {
        return Err(Error::Unsupported {
            what: name,
            message: format!("mesh format '.{ext}' is not read (STL, OBJ and COLLADA .dae are)"),
        });
    }
    let io = |source| Error::Io {
        path: name.clone(),
        source,
    };
    let len = std::fs::metadata(path).map_err(io)?.len();
    if len > MAX_FILE_BYTES {
        return Err(parse_error(
            &name,
            None,
            format!("{len} bytes, more than the {MAX_FILE_BYTES} a mesh may have"),
        ));
    }
    // bounded even when the size said is wrong (a device, a file growing)
    let mut bytes = Vec::new();
    std::io::Read::read_to_end(
        &mut std::io::Read::take(std::fs::File::open(path).map_err(io)?, MAX_FILE_BYTES + 1),
        &mut bytes,
    )
    .map_err(io)?;
    if bytes.len() as u64 > MAX_FILE_BYTES {
        return Err(parse_error(
            &name,
            None,
            format!("more than the {MAX_FILE_BYTES} bytes a mesh may have"),
        ));
    }
    let text = || String::from_utf8_lossy(&bytes);
    match ext.as_str() {
        "stl" => parse_stl(&bytes, &name),
        "obj" => parse_obj(&text(), &name),
        _ => parse_dae(&text(), &name),
    }
}

/// The file extensions [`read`] reads (lowercase).
///
/// ```
/// assert!(nullspace::io::mesh::READ_FORMATS.contains(&"dae"));
/// ```
pub const READ_FORMATS: [&str; 3] = ["stl", "obj", "dae"];

/// A row-major 4×4 transform.
type M4 = [[f64; 4]; 4];

const I4: M4 = [
    [1.0, 0.0, 0.0, 0.0],
    [0.0, 1.0, 0.0, 0.0],
    [0.0, 0.0, 1.0, 0.0],
    [0.0, 0.0, 0.0, 1.0],
];

fn mul4(a: &M4, b: &M4) -> M4 {
    std::array::from_fn(|r| std::array::from_fn(|c| (0..4).map(|k| a[r][k] * b[k][c]).sum()))
}

/// COLLADA's reader: the document, its elements by id, and the mesh being built.
struct Dae<'a, 'i> {
    doc: &'a roxmltree::Document<'i>,
    ids: HashMap<&'a str, roxmltree::Node<'a, 'i>>,
    source: &'a str,
    welder: Welder,
    count: usize,
}

fn dae_child<'a, 'i>(n: roxmltree::Node<'a, 'i>, tag: &str) -> Option<roxmltree::Node<'a, 'i>> {
    n.children().find(|c| c.tag_name().name() == tag)
}

impl<'a, 'i> Dae<'a, 'i> {
    fn error(&self, n: roxmltree::Node, message: String) -> Error {
        let line = self.doc.text_pos_at(n.range().start).row as usize;
        parse_error(self.source, Some(line), message)
    }

    fn numbers<T: std::str::FromStr>(&self, n: roxmltree::Node, limit: usize) -> Result<Vec<T>> {
        let text = n.text().unwrap_or("");
        let mut out = Vec::new();
        for w in text.split_whitespace() {
            if out.len() >= limit {
                return Err(self.error(
                    n,
                    format!("<{}>: more than {limit} numbers", n.tag_name().name()),
                ));
            }
            out.push(w.parse::<T>().map_err(|_| {
                self.error(
                    n,
                    format!("<{}>: '{w}' is not a number", n.tag_name().name()),
                )
            })?);
        }
        Ok(out)
    }

    /// The element an `url="#id"` or `source="#id"` names.
    fn target(&self, n: roxmltree::Node<'a, 'i>, attr: &str) -> Result<roxmltree::Node<'a, 'i>> {
        let url = n.attribute(attr).unwrap_or("");
        self.ids
            .get(url.trim_start_matches('#'))
            .copied()
            .ok_or_else(|| self.error(n, format!("{attr}=\"{url}\" names no element")))
    }

    /// A node's own transform: its `<matrix>`, `<translate>`, `<rotate>` and `<scale>`, in
    /// order.
    fn local(&self, node: roxmltree::Node) -> Result<M4> {
        let mut m = I4;
        for c in node.children().filter(|c| c.is_element()) {
            let v: Vec<f64> = match c.tag_name().name() {
                "matrix" | "translate" | "rotate" | "scale" => self.numbers(c, 16)?,
                _ => continue,
            };
            let t = match (c.tag_name().name(), v.as_slice()) {
                ("matrix", v) if v.len() == 16 => {
                    std::array::from_fn(|r| std::array::from_fn(|k| v[4 * r + k]))
                }
                ("translate", [x, y, z]) => [
                    [1.0, 0.0, 0.0, *x],
                    [0.0, 1.0, 0.0, *y],
                    [0.0, 0.0, 1.0, *z],
                    [0.0, 0.0, 0.0, 1.0],
                ],
                ("scale", [x, y, z]) => [
                    [*x, 0.0, 0.0, 0.0],
                    [0.0, *y, 0.0, 0.0],
                    [0.0, 0.0, *z, 0.0],
                    [0.0, 0.0, 0.0, 1.0],
                ],
                ("rotate", [x, y, z, deg]) => {
                    let n = (x * x + y * y + z * z).sqrt().max(1e-300);
                    let (x, y, z) = (x / n, y / n, z / n);
                    let (s, c) = deg.to_radians().sin_cos();
                    let t = 1.0 - c;
                    [
                        [t * x * x + c, t * x * y - s * z, t * x * z + s * y, 0.0],
                        [t * x * y + s * z, t * y * y + c, t * y * z - s * x, 0.0],
                        [t * x * z - s * y, t * y * z + s * x, t * z * z + c, 0.0],
                        [0.0, 0.0, 0.0, 1.0],
                    ]
                }
                (tag, _) => return Err(self.error(c, format!("<{tag}> with {} numbers", v.len()))),
            };
            m = mul4(&m, &t);
        }
        Ok(m)
    }

    /// A node and its children, placed by `parent`.
    fn node(&mut self, node: roxmltree::Node<'a, 'i>, parent: &M4, depth: usize) -> Result<()> {
        if depth > 64 {
            return Err(self.error(node, "nodes nested more than 64 deep".into()));
        }
        let m = mul4(parent, &self.local(node)?);
        for c in node.children().filter(|c| c.is_element()) {
            match c.tag_name().name() {
                "instance_geometry" => {
                    let g = self.target(c, "url")?;
                    self.geometry(g, &m)?;
                }
                "node" => self.node(c, &m, depth + 1)?,
                _ => {}
            }
        }
        Ok(())
    }

    /// The positions a `<vertices>` (or a `<source>`) element holds.
    fn positions(&self, input: roxmltree::Node<'a, 'i>) -> Result<Vec<[f32; 3]>> {
        let mut src = self.target(input, "source")?;
        if src.tag_name().name() == "vertices" {
            let pos = src
                .children()
                .find(|c| {
                    c.tag_name().name() == "input" && c.attribute("semantic") == Some("POSITION")
                })
                .ok_or_else(|| self.error(src, "<vertices> without a POSITION input".into()))?;
            src = self.target(pos, "source")?;
        }
        let array = dae_child(src, "float_array")
            .ok_or_else(|| self.error(src, "<source> without <float_array>".into()))?;
        let stride = dae_child(src, "technique_common")
            .and_then(|t| dae_child(t, "accessor"))
            .and_then(|a| a.attribute("stride"))
            .and_then(|s| s.parse::<usize>().ok())
            .unwrap_or(3)
            .max(3);
        let v: Vec<f32> = self.numbers(array, 9 * MAX_TRIANGLES)?;
        if v.iter().any(|x| !x.is_finite()) {
            return Err(self.error(array, "a coordinate is not finite".into()));
        }
        Ok(v.chunks_exact(stride).map(|c| [c[0], c[1], c[2]]).collect())
    }

    /// The triangles of a `<geometry>`'s `<triangles>`, `<polylist>` and `<polygons>`.
    fn geometry(&mut self, g: roxmltree::Node<'a, 'i>, m: &M4) -> Result<()> {
        let Some(mesh) = dae_child(g, "mesh") else {
            return Ok(()); // splines and the like are not drawn
        };
        for prim in mesh.children().filter(|c| c.is_element()) {
            let tag = prim.tag_name().name();
            if !matches!(tag, "triangles" | "polylist" | "polygons") {
                continue;
            }
            let inputs: Vec<roxmltree::Node> = prim
                .children()
                .filter(|c| c.tag_name().name() == "input")
                .collect();
            let offset = |c: &roxmltree::Node| {
                c.attribute("offset")
                    .and_then(|o| o.parse::<usize>().ok())
                    .unwrap_or(0)
            };
            let stride = inputs.iter().map(|c| offset(c) + 1).max().unwrap_or(1);
            let vertex = inputs
                .iter()
                .find(|c| c.attribute("semantic") == Some("VERTEX"))
                .ok_or_else(|| self.error(prim, format!("<{tag}> without a VERTEX input")))?;
            let (o, positions) = (offset(vertex), self.positions(*vertex)?);
            let ps: Vec<roxmltree::Node> = prim
                .children()
                .filter(|c| c.tag_name().name() == "p")
                .collect();
            let mut polygons: Vec<Vec<u32>> = Vec::new();
            let mut push = |p: &[u32], sizes: &mut dyn Iterator<Item = usize>| -> Result<()> {
                let mut at = 0;
                for n in sizes {
                    let poly = p.get(at * stride..(at + n) * stride).ok_or_else(|| {
                        self.error(prim, format!("<{tag}>: <p> is shorter than its counts say"))
                    })?;
                    polygons.push(
                        poly.chunks_exact(stride)
                            .filter_map(|v| v.get(o).copied())
                            .collect(),
                    );
                    at += n;
                    if polygons.len() > MAX_TRIANGLES {
                        return Err(self.error(
                            prim,
                            format!("more than the {MAX_TRIANGLES} triangles a mesh may have"),
                        ));
                    }
                }
                Ok(())
            };
            let limit = 9 * MAX_TRIANGLES * stride;
            match tag {
                "triangles" => {
                    for p in &ps {
                        let p: Vec<u32> = self.numbers(*p, limit)?;
                        push(&p, &mut std::iter::repeat_n(3, p.len() / (3 * stride)))?;
                    }
                }
                "polylist" => {
                    let counts: Vec<usize> = match dae_child(prim, "vcount") {
                        Some(v) => self.numbers(v, MAX_TRIANGLES)?,
                        None => Vec::new(),
                    };
                    let p: Vec<u32> = match ps.first() {
                        Some(p) => self.numbers(*p, limit)?,
                        None => Vec::new(),
                    };
                    push(&p, &mut counts.into_iter())?;
                }
                _ => {
                    for p in &ps {
                        let p: Vec<u32> = self.numbers(*p, limit)?;
                        push(&p, &mut std::iter::once(p.len() / stride))?;
                    }
                }
            }
            let mut tris: Vec<[[f32; 3]; 3]> = Vec::new();
            for poly in polygons {
                let corner = |k: usize| -> Result<[f32; 3]> {
                    let i = poly.get(k).copied().unwrap_or(u32::MAX) as usize;
                    let p = positions.get(i).ok_or_else(|| {
                        self.error(
                            prim,
                            format!(
                                "<{tag}>: vertex index {i} out of range ({} positions)",
                                positions.len()
                            ),
                        )
                    })?;
                    let v = [f64::from(p[0]), f64::from(p[1]), f64::from(p[2]), 1.0];
                    Ok(std::array::from_fn(|r| {
                        (0..4).map(|c| m[r][c] * v[c]).sum::<f64>() as f32
                    }))
                };
                for k in 1..poly.len().saturating_sub(1) {
                    if self.count + tris.len() >= MAX_TRIANGLES {
                        return Err(self.error(
                            prim,
                            format!("more than the {MAX_TRIANGLES} triangles a mesh may have"),
                        ));
                    }
                    tris.push([corner(0)?, corner(k)?, corner(k + 1)?]);
                }
            }
            self.count += tris.len();
            for t in tris {
                self.welder.triangle(t);
            }
        }
        Ok(())
    }
}

/// Parses a COLLADA (`.dae`) file's triangles: the `<triangles>`, `<polylist>` and
/// `<polygons>` of every `<geometry>` instanced in the visual scene, placed by the nodes'
/// `<matrix>`, `<translate>`, `<rotate>` and `<scale>`, in metres (`<unit meter>`) with z up
/// (a `Y_UP` file is turned y → z, as ROS viewers do). Materials and textures are not read.
///
/// # Errors
///
/// [`Error::Parse`] with the line for malformed XML, a reference to a missing element, an
/// index out of range, a bad number, too many triangles, or a file without triangles.
///
/// # Examples
///
/// ```
/// let dae = r##"<COLLADA><asset><unit meter="0.001"/><up_axis>Z_UP</up_axis></asset>
///   <library_geometries><geometry id="g"><mesh>
///     <source id="p"><float_array id="pa" count="9">0 0 0 1000 0 0 0 1000 0</float_array>
///       <technique_common><accessor source="#pa" count="3" stride="3"/></technique_common></source>
///     <vertices id="v"><input semantic="POSITION" source="#p"/></vertices>
///     <triangles count="1"><input semantic="VERTEX" source="#v" offset="0"/><p>0 1 2</p></triangles>
///   </mesh></geometry></library_geometries>
///   <library_visual_scenes><visual_scene id="s"><node><translate>0 0 500</translate>
///     <instance_geometry url="#g"/></node></visual_scene></library_visual_scenes>
///   <scene><instance_visual_scene url="#s"/></scene></COLLADA>"##;
/// let m = nullspace::io::mesh::parse_dae(dae, "tri.dae").unwrap();
/// assert_eq!(m.triangles.len(), 1);
/// assert_eq!(m.bounds(), Some(([0.0, 0.0, 0.5], [1.0, 1.0, 0.5])));
/// ```
pub fn parse_dae(text: &str, source: &str) -> Result<Mesh> {
    let opts = roxmltree::ParsingOptions {
        allow_dtd: true,
        ..Default::default()
    };
    let doc = roxmltree::Document::parse_with_options(text, opts).map_err(|e| {
        parse_error(
            source,
            Some(e.pos().row as usize),
            format!("malformed XML: {e}"),
        )
    })?;
    let ids = doc
        .descendants()
        .filter_map(|n| Some((n.attribute("id")?, n)))
        .collect();
    let mut dae = Dae {
        doc: &doc,
        ids,
        source,
        welder: Welder::default(),
        count: 0,
    };
    let asset = dae_child(doc.root_element(), "asset");
    let meter = asset
        .and_then(|a| dae_child(a, "unit"))
        .and_then(|u| u.attribute("meter"))
        .and_then(|m| m.parse::<f64>().ok())
        .filter(|m| m.is_finite() && *m > 0.0)
        .unwrap_or(1.0);
    let up = asset
        .and_then(|a| dae_child(a, "up_axis"))
        .and_then(|u| u.text())
        .unwrap_or("Z_UP")
        .trim();
    let mut root: M4 = std::array::from_fn(|r| {
        std::array::from_fn(|c| {
            if r == c && r < 3 {
                meter
            } else {
                f64::from(u8::from(r == 3 && c == 3))
            }
        })
    });
    if up == "Y_UP" {
        // (x, y, z) → (x, −z, y): y up becomes z up
        root = mul4(
            &root,
            &[
                [1.0, 0.0, 0.0, 0.0],
                [0.0, 0.0, -1.0, 0.0],
                [0.0, 1.0, 0.0, 0.0],
                [0.0, 0.0, 0.0, 1.0],
            ],
        );
    }
    let scene = doc
        .descendants()
        .find(|n| n.tag_name().name() == "instance_visual_scene")
        .map(|n| dae.target(n, "url"))
        .transpose()?
        .or_else(|| {
            doc.descendants()
                .find(|n| n.tag_name().name() == "visual_scene")
        });
    match scene {
        Some(s) => {
            for n in s.children().filter(|c| c.tag_name().name() == "node") {
                dae.node(n, &root, 0)?;
            }
        }
        None => {
            let geometries: Vec<_> = doc
                .descendants()
                .filter(|n| n.tag_name().name() == "geometry")
                .collect();
            for g in geometries {
                dae.geometry(g, &root)?;
            }
        }
    }
    if dae.welder.mesh.triangles.is_empty() {
        return Err(parse_error(
            source,
            None,
            "a COLLADA file without triangles".into(),
        ));
    }
    Ok(dae.welder.mesh)
}

/// Where a URDF mesh file name points: `package://pkg/rest` is looked up as `DIR/pkg/rest`
/// then `DIR/rest` for each of `package_paths` in turn (as ROS does with its package
/// path); `file://path` is `path`; any other name is a path, relative to `model_dir` when it
/// is relative. Returns the first candidate that exists.
///
/// # Errors
///
/// [`Error::Io`] (not found) listing every place looked at when none exists.
///
/// # Examples
///
/// ```
/// use nullspace::io::mesh::resolve;
/// use std::path::PathBuf;
/// let dir = std::env::temp_dir().join(format!("ns-resolve-{}", std::process::id()));
/// std::fs::create_dir_all(dir.join("robot/meshes")).unwrap();
/// std::fs::write(dir.join("robot/meshes/a.stl"), "solid").unwrap();
/// let found = resolve("package://robot/meshes/a.stl", None, &[dir.clone()]).unwrap();
/// assert_eq!(found, dir.join("robot/meshes/a.stl"));
/// assert!(resolve("package://robot/meshes/b.stl", None, &[dir.clone()]).is_err());
/// std::fs::remove_dir_all(&dir).unwrap();
/// ```
pub fn resolve(
    filename: &str,
    model_dir: Option<&Path>,
    package_paths: &[PathBuf],
) -> Result<PathBuf> {
    let candidates: Vec<PathBuf> = if let Some(rest) = filename.strip_prefix("package://") {
        let after_pkg = rest.split_once('/').map_or("", |(_, r)| r);
        package_paths
            .iter()
            .flat_map(|d| [d.join(rest), d.join(after_pkg)])
            .collect()
    } else {
        let path = Path::new(filename.strip_prefix("file://").unwrap_or(filename));
        match model_dir {
            Some(dir) if path.is_relative() => vec![dir.join(path)],
            _ => vec![path.to_path_buf()],
        }
    };
    if let Some(found) = candidates.iter().find(|p| p.is_file()) {
        return Ok(found.clone());
    }
    let looked = if candidates.is_empty() {
        "no --package-path given".to_string()
    } else {
        format!(
            "looked at {}",
            candidates
                .iter()
                .map(|p| p.display().to_string())
                .collect::<Vec<_>>()
                .join(", ")
        )
    };
    Err(Error::Io {
        path: filename.to_string(),
        source: std::io::Error::new(
            std::io::ErrorKind::NotFound,
            format!("mesh not found ({looked})"),
        ),
    })
}

impl Mesh {
    /// The axis-aligned bounding box (min, max) of the vertices used by triangles, `None`
    /// without triangles.
    ///
    /// ```
    /// assert_eq!(nullspace::io::mesh::Mesh::default().bounds(), None);
    /// ```
    pub fn bounds(&self) -> Option<([f32; 3], [f32; 3])> {
        let mut it = self
            .triangles
            .iter()
            .flatten()
            .filter_map(|&i| self.vertices.get(i as usize));
        let first = *it.next()?;
        Some(it.fold((first, first), |(mut lo, mut hi), p| {
            for k in 0..3 {
                lo[k] = lo[k].min(p[k]);
                hi[k] = hi[k].max(p[k]);
            }
            (lo, hi)
        }))
    }

    /// The mesh clustered on a grid of `cells` per side of its bounding box's largest side.
    fn clustered(&self, cells: usize) -> Mesh {
        let Some((lo, hi)) = self.bounds() else {
            return Mesh::default();
        };
        let side = (0..3)
            .map(|k| hi[k] - lo[k])
            .fold(0f32, f32::max)
            .max(1e-30);
        let h = side / cells as f32;
        let cell = |p: &[f32; 3]| -> [u32; 3] {
            std::array::from_fn(|k| (((p[k] - lo[k]) / h) as u32).min(cells as u32 - 1))
        };
        let mut ids: HashMap<[u32; 3], u32> = HashMap::new();
        let mut sums: Vec<([f64; 3], u32)> = Vec::new();
        let map: Vec<u32> = self
            .vertices
            .iter()
            .map(|p| {
                let next = sums.len() as u32;
                let id = *ids.entry(cell(p)).or_insert_with(|| {
                    sums.push(([0.0; 3], 0));
                    next
                });
                if let Some((s, n)) = sums.get_mut(id as usize) {
                    for k in 0..3 {
                        s[k] += f64::from(p[k]);
                    }
                    *n += 1;
                }
                id
            })
            .collect();
        let mut seen = std::collections::HashSet::new();
        let triangles = self
            .triangles
            .iter()
            .filter_map(|t| {
                let m = t.map(|i| map.get(i as usize).copied().unwrap_or(0));
                let mut key = m;
                key.sort_unstable();
                (m[0] != m[1] && m[1] != m[2] && m[0] != m[2] && seen.insert(key)).then_some(m)
            })
            .collect();
        let vertices = sums
            .iter()
            .map(|(s, n)| s.map(|x| (x / f64::from((*n).max(1))) as f32))
            .collect();
        Mesh {
            vertices,
            triangles,
        }
    }

    /// The mesh with at most `budget` triangles: itself when it fits, else the finest
    /// vertex clustering that fits (see the module docs); unused vertices are dropped.
    ///
    /// ```
    /// use nullspace::io::mesh::Mesh;
    /// // a 100 × 100 grid of squares: 20 000 triangles
    /// let n = 101u32;
    /// let vertices = (0..n * n).map(|i| [(i % n) as f32, (i / n) as f32, 0.0]).collect();
    /// let triangles = (0..n - 1).flat_map(|y| (0..n - 1).flat_map(move |x| {
    ///     let i = y * n + x;
    ///     [[i, i + 1, i + n + 1], [i, i + n + 1, i + n]]
    /// })).collect();
    /// let small = Mesh { vertices, triangles }.decimate(1000);
    /// assert!(small.triangles.len() <= 1000 && small.triangles.len() > 200);
    /// ```
    pub fn decimate(&self, budget: usize) -> Mesh {
        if self.triangles.len() <= budget {
            return self.compacted();
        }
        let (mut lo, mut hi) = (1usize, 1024usize);
        let mut best = Mesh::default();
        while lo <= hi {
            let mid = (lo + hi) / 2;
            let m = self.clustered(mid);
            if m.triangles.len() <= budget {
                best = m;
                lo = mid + 1;
            } else {
                hi = mid - 1;
            }
        }
        best.compacted()
    }

    /// The mesh without the vertices no triangle uses.
    fn compacted(&self) -> Mesh {
        let mut map: Vec<Option<u32>> = vec![None; self.vertices.len()];
        let mut vertices = Vec::new();
        let triangles = self
            .triangles
            .iter()
            .map(|t| {
                t.map(|i| {
                    let slot = map.get_mut(i as usize);
                    match slot {
                        Some(Some(j)) => *j,
                        Some(s) => {
                            let j = vertices.len() as u32;
                            vertices
                                .push(self.vertices.get(i as usize).copied().unwrap_or([0.0; 3]));
                            *s = Some(j);
                            j
                        }
                        None => 0,
                    }
                })
            })
            .collect();
        Mesh {
            vertices,
            triangles,
        }
    }
}
