fn main() {
    use silentblock::backend::*;
    use silentblock::model::*;
    let m = Model::paper();
    let d = Design::baseline(&m.params.design);
    let mut g = GpuBackend::new(gpu::AdapterPolicy::AnyAdapter).unwrap();
    let st = g.final_states(&m, &[d]).unwrap();
    println!("a_x: {:?}\na_z: {:?}", st[0].a_x, st[0].a_z);
}
