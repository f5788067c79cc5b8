fn main() {
    use silentblock::model::*;
    let m = Model::paper();
    println!("{:?}", m.tire);
    println!("preload {:?} Fsp0 {}", m.preload, m.spring_preload());
    let c0 = Design::baseline(&m.params.design);
    let k = kc::evaluate(&m, &c0);
    println!("{} {} {} {} {}", k.r1.response.to_degrees(), k.r2.response.to_degrees(), k.r3.response.to_degrees(), k.r5.response.to_degrees(), k.longitudinal_compliance*1e6);
    let t0 = std::time::Instant::now();
    let (o, tr) = dynamics::simulate_traced(&m, &c0, 10); let mut s=String::new(); for i in 0..tr.t.len() { s += &format!("{},{},{},{}\n", tr.t[i], tr.a_x[i], tr.module_ext[i], tr.tire_fz[i]); } std::fs::write("/tmp/ours.csv", s).unwrap();
    println!("{:?} {:?}", o, t0.elapsed());
}
#[allow(dead_code)]
fn dump() {}
