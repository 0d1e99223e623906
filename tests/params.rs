use kneesim::*;
use kneesim::recording::{check_size, RecordingKind};
#[test]
fn explore() {
    for slide in ["[0, 5]", "[0, -5]", "[0, 20]", "[0, -20]", "[0, 0.9]"] {
        let mut p = Params::default();
        p.set("r_source", "model3").unwrap();
        p.set("eq7_slide", slide).unwrap();
        let t0 = std::time::Instant::now();
        println!("slide {slide}: {:?} {:?}", Model::new(p).map(|_| ()).map_err(|e| e.to_string()), t0.elapsed());
    }
    let mut p = Params::default();
    p.set("r_source", "model3").unwrap();
    p.set("dt", "0.01").unwrap();
    let t0 = std::time::Instant::now();
    let m = Model::new(p).unwrap();
    println!("model3 build {:?}", t0.elapsed());
    let t0 = std::time::Instant::now();
    let n = kneesim::flexion::FlexionRun::new(&m, true).unwrap().collect_all().unwrap().len();
    println!("condyle run {n} {:?}", t0.elapsed());
    let t0 = std::time::Instant::now();
    let n = kneesim::flexion::FlexionRun::new(&m, false).unwrap().collect_all().unwrap().len();
    println!("plain run {n} {:?}", t0.elapsed());
    // min_dt suggestion
    let mut p = Params::default();
    p.set("recording.max_output_mib", "1").unwrap();
    let m = Model::new(p.clone()).unwrap();
    let e = check_size(&m, &[RecordingKind::Flexion]).unwrap_err();
    println!("{e}");
    if let InputError::TooLarge { min_dt, .. } = e {
        p.set("dt", &format!("{min_dt:?}")).unwrap();
        let m = Model::new(p.clone()).unwrap();
        println!("with min_dt exact: {:?}", check_size(&m, &[RecordingKind::Flexion]).map_err(|e| e.to_string()));
    }
    let mut p = Params::default();
    p.set("dt", "5e-7").unwrap();
    let t0 = std::time::Instant::now();
    let m = Model::new(p.clone()).unwrap();
    let e = check_size(&m, &RecordingKind::ALL).unwrap_err();
    println!("{e} {:?}", t0.elapsed());
    if let InputError::TooLarge { min_dt, .. } = e {
        let s = format!("{min_dt:.3e}");
        p.set("dt", &s).unwrap();
        let m = Model::new(p.clone()).unwrap();
        println!("with min_dt printed {s}: {:?}", check_size(&m, &RecordingKind::ALL).map_err(|e| e.to_string()));
    }
    let mut p = Params::default();
    p.set("eta_sweep.eta_max_kg_per_m", "1000").unwrap();
    p.set("eta_sweep.eta_step_kg_per_m", "1").unwrap();
    println!("eta sweep 1000: {:?} {}", p.validate(), kneesim::sweep::eta_values(&p).len());
    let mut p = Params::default();
    p.set("contact.model1.roll_slide_ratio", "0.3").unwrap();
    println!("ratio 0.3: {:?}", p.validate());
    let m = kneesim::contact::model1(&p.contact);
    println!("{:?}", m.solve(&kneesim::contact::theta_grid(&p.contact)).map(|v| v.len()).map_err(|e| e.to_string()));
    for k in ["trajectory.theta_start_deg","exo.theta_align_deg","knee.r_pj_mm"] {
        println!("{k} {:?}", Params::default().get_f64(k));
    }
    let mut leaves: Vec<_> = kneesim::params::FIELDS.iter().map(|f| f.path.rsplit('.').next().unwrap()).collect();
    leaves.sort(); let n = leaves.len(); leaves.dedup(); println!("dup leaves: {}", n - leaves.len());
}
