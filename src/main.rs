fn main() {
    use silentblock::model::*;
    let m = Model::paper();
    let c0 = Design::baseline(&m.params.design);
    let md = modes::analyse(&m, &c0);
    for x in md.oscillatory.iter().chain(md.real.iter()) {
        println!("{:32} {:8.3} Hz z={:.4} {:?} {:?}", x.label, x.frequency_hz, x.damping_ratio, x.eigenvalue, x.energy.map(|e| (e*100.0).round()));
    }
}
