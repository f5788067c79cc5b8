fn main() {
    use silentblock::backend::*;
    use silentblock::model::*;
    let m = Model::paper();
    let n: usize = std::env::args().nth(1).map(|s| s.parse().unwrap()).unwrap_or(64);
    let designs: Vec<Design> = (0..n).map(|i| { let u = [(i as f64 * 0.37) % 1.0, (i as f64 * 0.61) % 1.0, (i as f64 * 0.13) % 1.0, (i as f64 * 0.77) % 1.0, (i as f64 * 0.29) % 1.0]; Design::from_unit(&u, &m.params.design) }).collect();
    let mut g = GpuBackend::new(gpu::AdapterPolicy::AnyAdapter).unwrap();
    let t0 = std::time::Instant::now();
    let ge = g.evaluate(&m, &designs, &NoProgress).unwrap();
    let tg = t0.elapsed();
    let t0 = std::time::Instant::now();
    let ce = CpuBackend::new(Precision::F64).evaluate(&m, &designs, &NoProgress).unwrap();
    let tc = t0.elapsed();
    let fe = CpuBackend::new(Precision::F32).evaluate(&m, &designs, &NoProgress).unwrap();
    let (mut w64, mut w32, mut f32v64, mut kcw) = (0f64, 0f64, 0f64, 0f64);
    for ((a, b), f) in ge.iter().zip(&ce).zip(&fe) {
        w64 = w64.max(((a.dynamic.r4 - b.dynamic.r4)/b.dynamic.r4).abs());
        w32 = w32.max(((a.dynamic.r4 - f.dynamic.r4)/f.dynamic.r4).abs());
        f32v64 = f32v64.max(((f.dynamic.r4 - b.dynamic.r4)/b.dynamic.r4).abs());
        for (x, y) in [(a.kc.r1.response, b.kc.r1.response),(a.kc.r2.response, b.kc.r2.response),(a.kc.r3.response, b.kc.r3.response),(a.kc.r5.response, b.kc.r5.response)] { kcw = kcw.max((x-y).abs().to_degrees()); }
    }
    println!("gpu {:?} cpu {:?}\nr4 rel: gpu-cpu64 {:e} gpu-cpu32 {:e} cpu32-cpu64 {:e} kc max deg {:e}", tg, tc, w64, w32, f32v64, kcw);
}
