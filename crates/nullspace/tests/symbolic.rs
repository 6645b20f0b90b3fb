use nullspace::symbolic::{self, output};

#[test]
fn probe() {
    for s in ["builtin:ex1", "builtin:ex2"] {
        let sc = nullspace::io::scenario::load(s, &[]).unwrap();
        let t = std::time::Instant::now();
        let d = symbolic::Derivation::new(&sc, &symbolic::Options::default());
        match d {
            Ok(d) => println!("{}\n{:?}", output::text(&d, 100), t.elapsed()),
            Err(e) => println!("ERR {e}"),
        }
    }
}
#[test]
fn probe_ex1() {
    let sc = nullspace::io::scenario::load("builtin:ex1", &[]).unwrap();
    let mut o = symbolic::Options::default();
    o.check_points = 0;
    let d = symbolic::Derivation::new(&sc, &o).unwrap();
    println!("{}", output::text(&d, 100));
    let p = nullspace::symbolic::poly::Point {
        q: vec![0.3, 0.7, -0.4],
        v: vec![0.0; 3],
        parameters: d.symbols.parameter_values.clone(),
    };
    for q in &d.quantities {
        println!("{} {}", q.name, d.evaluate(q, &p));
    }
    println!("{:?}", sc.stack.as_ref().unwrap().levels());
}
