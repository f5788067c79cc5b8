//! Designs x events as one batch of (design, event) pairs (`Backend::evaluate_events`): every
//! backend gives each pair the evaluation that the event's own batch gives it, bit for bit,
//! whatever the events differ in (road, speed, time step, duration) and however the GPU cuts
//! the pairs into sub-batches and submissions.

use silentblock::backend::gpu::GpuOptions;
use silentblock::backend::vector::VectorBackend;
use silentblock::backend::{Backend, CpuBackend, Evaluation, NoProgress, Precision};
use silentblock::model::params::RoadKind;
use silentblock::model::{Design, Model, Params};
use silentblock::search::sample::uniform_log;

/// Four events that differ in everything an event holds.
fn events() -> Vec<Model> {
    let event = |road: RoadKind, speed_km_h: f64, step: f64, duration: f64| {
        let mut p = Params::default();
        p.event.road = road;
        p.event.speed = speed_km_h / 3.6;
        p.event.step = step;
        p.event.steps = (duration / step).round() as u32;
        Model::new(p).unwrap()
    };
    vec![
        event(RoadKind::default(), 60.0, 1e-4, 0.25),
        event(
            RoadKind::of("pothole", &[0.03, 0.06, 0.28]),
            40.0,
            1e-4,
            0.3,
        ),
        event(RoadKind::of("ramp", &[0.04, 0.08]), 80.0, 2e-4, 0.2),
        event(RoadKind::of("trapezoid", &[0.1, 0.3]), 30.0, 1e-4, 0.35),
    ]
}

fn designs(m: &Model) -> Vec<Design> {
    let mut d = uniform_log(&m.params.design, 13, 21);
    d.push(Design::baseline(&m.params.design));
    d
}

fn same(a: &Evaluation, b: &Evaluation) -> bool {
    format!("{a:?}") == format!("{b:?}")
}

/// `backend`'s batch of pairs against its event-by-event batches.
fn check(label: &str, backend: &mut dyn Backend, models: &[Model]) {
    let ds = designs(&models[0]);
    let refs: Vec<&Model> = models.iter().collect();
    let pairs = backend.evaluate_events(&refs, &ds, &NoProgress).unwrap();
    assert_eq!(pairs.len(), models.len(), "{label}: one list per event");
    for (e, m) in models.iter().enumerate() {
        let alone = backend.evaluate(m, &ds, &NoProgress).unwrap();
        assert_eq!(pairs[e].len(), ds.len(), "{label} event {e}");
        for (d, (a, b)) in pairs[e].iter().zip(&alone).enumerate() {
            assert!(
                same(a, b),
                "{label}: event {e} design {d} differs in the batch of pairs:\n{a:?}\n{b:?}"
            );
        }
    }
}

#[test]
fn every_cpu_backend_evaluates_a_batch_of_pairs_as_each_event_alone() {
    let models = events();
    check("cpu f64", &mut CpuBackend::new(Precision::F64), &models);
    check("cpu f32", &mut CpuBackend::new(Precision::F32), &models);
    check(
        "lanes f64",
        &mut VectorBackend::new(Precision::F64),
        &models,
    );
    check(
        "lanes f32",
        &mut VectorBackend::new(Precision::F32),
        &models,
    );
}

#[test]
fn the_kernel_evaluates_a_batch_of_pairs_as_each_event_alone() {
    let Some(mut g) =
        crate::common::gpu("the_kernel_evaluates_a_batch_of_pairs_as_each_event_alone")
    else {
        return;
    };
    let mut models = events();
    check("gpu", &mut *g, &models);
    // Sub-batches that straddle events, and submissions of a fixed odd length that end
    // inside every event but the longest.
    g.options = GpuOptions {
        max_batch: Some(9),
        steps_per_submit: Some(777),
        ..GpuOptions::default()
    };
    check("gpu in sub-batches of 9", &mut *g, &models);
    // Another car (a stiffer coil) among the events: its record in the same batch.
    let mut p = models[1].params.clone();
    p.module.coil_rate *= 1.5;
    models.push(Model::new(p).unwrap());
    check("gpu over two cars", &mut *g, &models);
}

/// The vector backend asking for batches of `pairs` pairs, as a GPU does.
struct Gathering(VectorBackend, usize);

impl Backend for Gathering {
    fn describe(&self) -> String {
        self.0.describe()
    }
    fn precision(&self) -> Precision {
        self.0.precision()
    }
    fn evaluate_events(
        &mut self,
        models: &[&Model],
        designs: &[Design],
        progress: &dyn silentblock::backend::Progress,
    ) -> Result<Vec<Vec<Evaluation>>, silentblock::backend::BackendError> {
        self.0.evaluate_events(models, designs, progress)
    }
    fn preferred_pairs(&self) -> Option<usize> {
        Some(self.1)
    }
}

#[test]
fn a_sweep_that_gathers_parts_into_larger_batches_writes_the_same_parts() {
    use silentblock::run::sweep::{self, RunOptions, Shard};
    let text = "[event]\nduration_s = 0.2\n\
                [sweep]\nvary = [\"k1\", \"k2\", \"k4\"]\nsampler = \"lhs\"\ncount = 40\nseed = 3\nbatch = 8\n\
                [[events]]\nname = \"bump\"\n\
                [[events]]\nname = \"pothole\"\nroad = \"pothole\"\ndepth_mm = 30\nramp_mm = 60\nfloor_mm = 280\nspeed_km_h = 40\n\
                [[events]]\nname = \"fast\"\nspeed_km_h = 90\n";
    let file = sweep::spec::parse(text, "gather.toml").unwrap();
    let root = std::env::temp_dir().join(format!("silentblock-gather-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&root);
    let run = |name: &str, backend: &mut dyn Backend| {
        let out = root.join(name);
        sweep::dir::create(&out).unwrap();
        let options = RunOptions {
            out: out.clone(),
            resume: false,
            repair: false,
            shard: Shard::ALL,
        };
        let report = sweep::run(&file, backend, &options, &NoProgress).unwrap();
        (report, sweep::layout().read_dir(&out).unwrap())
    };
    let (alone, a) = run("alone", &mut VectorBackend::new(Precision::F64));
    // 8 designs x 3 events = 24 pairs a part: 50 pairs gather three parts, the last two.
    let (gathered, b) = run(
        "gathered",
        &mut Gathering(VectorBackend::new(Precision::F64), 50),
    );
    assert_eq!((alone.parts_written, gathered.parts_written), (5, 5));
    assert_eq!(alone.backend_batches, 5);
    assert_eq!(alone.largest_batch_pairs, 24);
    assert_eq!(gathered.backend_batches, 2);
    assert_eq!(gathered.largest_batch_pairs, 72);
    assert_eq!(a.rows(), 40 * 3);
    assert!(
        format!("{a:?}") == format!("{b:?}"),
        "the gathered sweep's rows differ"
    );
    let _ = std::fs::remove_dir_all(&root);
}
