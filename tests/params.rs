use kneesim::*;
#[test]
fn explore() {
    let cases = [
        "[exo]\netaa = 1",
        "[exo]\neta_kg_per_m = \"abc\"",
        "[exo]\neta_kg_per_m = true",
        "[knee]\neq8_mm = 5",
        "[knee]\neq8_mm = [1, \"a\"]",
        "[knee]\nr_source = \"foo\"",
        "[foo]\nx = 1",
        "[trajectory]\ndt = 1",
        "[trajectory]\ndt_ss = 1",
        "[exo]\nassembly = \"x\"",
        "exo = 1",
        "[exo]\neta_kg_per_m = 1\n[exo]\n",
        "[exo]\neta_kg_per_m = nan",
        "[knee]\neq8_mm = [1, nan]",
        "[exo]\neta_kg_per_m = 1e400",
    ];
    for c in cases {
        match Params::from_toml_str(c) {
            Ok(p) => println!("{c:?} -> OK validate: {:?}", p.validate().map_err(|e| e.to_string())),
            Err(e) => println!("{c:?} -> {e:?}\n    {e}"),
        }
    }
    for (k, v) in [("etaa", "1"), ("exo.etaa", "1"), ("eta", "1e400"), ("eta", "\"x\""), ("singular_condition", "1e20"), ("eq8_mm", "[1,2]"), ("r_source", "model3"), ("r_source", "5")] {
        let mut p = Params::default();
        println!("set {k}={v}: {:?}", p.set(k, v).map_err(|e| e.to_string()));
    }
    let mut p = Params::default();
    p.set("exo.singular_condition", "1e20").unwrap();
    let t = p.to_commented_toml();
    println!("{:?}", Params::from_toml_str(&t).map_err(|e| e.to_string()));
    for dt in ["1e-300", "1e-20", "1e-7"] {
        let mut p = Params::default();
        p.set("dt", dt).unwrap();
        let t0 = std::time::Instant::now();
        let m = Model::new(p);
        match m {
            Ok(m) => println!("dt {dt}: len {} in {:?}; size {:?}", m.grid.len(), t0.elapsed(), kneesim::recording::check_size(&m, &kneesim::recording::RecordingKind::ALL).map_err(|e| e.to_string())),
            Err(e) => println!("dt {dt}: {e}"),
        }
    }
    let mut p = Params::default();
    p.set("exo.upper_link_length_m", "0.001").unwrap();
    println!("{:?}", Model::new(p).map_err(|e| e.to_string()));
}
