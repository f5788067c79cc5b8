//! Every physical constant of the model, in SI, with the paper's car and bump as the default.
//!
//! This is the one place where a value of `shared/MODEL.md` lives in the code. Scenario files
//! (`crate::scenario`) override these fields in user units; nothing else defines a constant.

use super::road::kinds::{self, Class, KINDS, Kind, Place as RoadPlace};

/// Millimetres to metres.
pub const MM: f64 = 1e-3;
/// kN/mm to N/m.
pub const KN_PER_MM: f64 = 1e6;
/// N/mm to N/m.
pub const N_PER_MM: f64 = 1e3;

/// Index of the spring-damper module among the six line elements (rods are 0..5).
pub const MODULE: usize = 5;
/// Number of rods, and of design variables.
pub const RODS: usize = 5;

/// Progression delta_p of the bushings where a study asks for progressive bushings without a
/// value, m (MODEL.md 4.2, 1.3: **assumed**).
pub const DEFAULT_PROGRESSION: f64 = 2.0 * MM;

/// The floor of the progression delta_p, m (MODEL.md 4.2, 1.4): a bushing whose tangent
/// doubles within half a millimetre is a hard stop. Halving dt moves r4 at the box's 32
/// corners by at most 1.31e-4 at this floor, as much as it does with linear bushings
/// (1.33e-4, at the stiff corner), so no higher floor brings that corner below 1e-4.
pub const MIN_PROGRESSION: f64 = 0.5 * MM;

/// Most tire rays a scenario may have (one definition for the scenario's rule and the GPU
/// backend's check: a car's rays go to the kernel's ray tables, `backend::gpu::car`).
pub const MAX_RAYS: usize = 255;
/// Most RK4 steps of one event: its steps + 1 samples are counted exactly in f32 (below 2^24)
/// by the kernel's statistics. The scenario's rule and the GPU backend both read this.
pub const MAX_STEPS: u32 = (1 << 24) - 1;

/// Complete parameter set of one scenario (SI units throughout).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Params {
    pub vehicle: Vehicle,
    pub module: SpringDamperModule,
    pub tire: Tire,
    pub bushings: Bushings,
    pub event: BumpEvent,
    pub kc: KcSpec,
    pub design: DesignSpace,
    pub limits: Limits,
}

/// Bounds past which a bump-event state counts as diverged (numerically, not physically
/// plausible). A candidate that crosses one is flagged with the step, not a crash.
#[derive(Clone, Debug, PartialEq)]
pub struct Limits {
    /// Largest |extension| of any element, m. Default 0.25 (about half the shortest rod).
    pub extension: f64,
    /// Largest carrier rotation |theta|, rad. Default 1.
    pub rotation: f64,
    /// Largest |Z_a| and |q_z|, m. Default 0.5.
    pub vertical_travel: f64,
}

impl Default for Limits {
    fn default() -> Self {
        Self {
            extension: 0.25,
            rotation: 1.0,
            vertical_travel: 0.5,
        }
    }
}

/// Geometry, masses and inertias of the quarter car (MODEL.md sections 1, 4.1).
#[derive(Clone, Debug, PartialEq)]
pub struct Vehicle {
    /// Body-side joint centres A1..A5 of the rods and A6 of the module top mount, m, relative to
    /// the wheel centre B0 in the design position.
    pub body_points: [[f64; 3]; 6],
    /// Carrier-side joint centres B1..B5 of the rods and C1 of the module, m.
    pub carrier_points: [[f64; 3]; 6],
    /// Wheel-carrier centre of gravity Bcg, m.
    pub carrier_cg: [f64; 3],
    /// Sprung mass m_a (quarter body), kg. Default 450.
    pub sprung_mass: f64,
    /// Tire and rim m_w, kg, at B0. Default 16.
    pub wheel_mass: f64,
    /// Wheel carrier m_b, kg, at Bcg. Default 18.
    pub carrier_mass: f64,
    /// Rod masses m_1..m_5, kg, split half to each end. Default [3, 3, 1.8, 1, 1].
    pub rod_masses: [f64; RODS],
    /// Wheel I_xx = I_zz, kg m^2. Default 0.7.
    pub wheel_inertia_xx_zz: f64,
    /// Wheel spin inertia I_yy, kg m^2 (gyroscopic moment only). Default 1.4.
    pub wheel_inertia_yy: f64,
    /// Carrier inertia about Bcg: [Ixx, Iyy, Izz, Ixy, Ixz, Iyz], kg m^2; the tensor is
    /// [[Ixx,-Ixy,-Ixz],[-Ixy,Iyy,-Iyz],[-Ixz,-Iyz,Izz]].
    pub carrier_inertia: [f64; 6],
    /// Moment arm of the contact forces r_w, m. Default 0.31.
    pub moment_arm: f64,
    /// Pneumatic trail t, m. Default 0.03.
    pub pneumatic_trail: f64,
    /// Gravity g, m/s^2. Default 9.81.
    pub gravity: f64,
}

/// Piecewise-linear damper branch: slope `low` up to `knee` speed, `high` beyond.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DamperBranch {
    /// Knee speed, m/s.
    pub knee: f64,
    /// Damping coefficient below the knee, N s/m.
    pub low: f64,
    /// Damping coefficient above the knee, N s/m.
    pub high: f64,
}

/// Spring-damper module C1-A6 (MODEL.md section 4.3; values assumed there).
#[derive(Clone, Debug, PartialEq)]
pub struct SpringDamperModule {
    /// Coil spring rate k_c, N/m. Default 32 N/mm.
    pub coil_rate: f64,
    /// Jounce bumper gap g_b (compression), m. Default 50 mm.
    pub bumper_gap: f64,
    /// Jounce bumper linear rate k_b1, N/m. Default 100 N/mm.
    pub bumper_k1: f64,
    /// Jounce bumper quadratic rate k_b2, N/m^2. Default 20 N/mm^2.
    pub bumper_k2: f64,
    /// Rebound spring gap g_r (extension), m. Default 70 mm.
    pub rebound_gap: f64,
    /// Rebound spring rate k_rb, N/m. Default 200 N/mm.
    pub rebound_rate: f64,
    /// Top-mount bushing rate k_tm in series with the damper, N/m. Default 2000 N/mm.
    pub top_mount_rate: f64,
    /// Damper in extension (positive force and speed).
    pub damper_extension: DamperBranch,
    /// Damper in compression.
    pub damper_compression: DamperBranch,
}

/// Radial-interradial spring tire (MODEL.md section 4.4).
#[derive(Clone, Debug, PartialEq)]
pub struct Tire {
    /// Unloaded radius R0, m. Default 0.316 (205/55 R16).
    pub unloaded_radius: f64,
    /// Rays span -half..+half from straight down, rad. Default 60 deg.
    pub ray_half_angle: f64,
    /// Number of rays, odd. Default 121 (1 deg spacing).
    pub ray_count: usize,
    /// Interradial to radial stiffness ratio k_ir / k_r. Default 0.5 (assumed).
    pub interradial_ratio: f64,
    /// Stiffness-proportional ray damping beta_t, s. Default 5.8e-4 (assumed).
    pub damping: f64,
    /// Target flat-road tangent vertical stiffness k_tz at the static load, N/m. Default 280 N/mm.
    pub vertical_rate: f64,
    /// Half-width of the central difference that defines k_tz, m. Default 1 mm.
    pub calibration_step: f64,
    /// Contact ramp delta_s, m: a ray's damping grows from nothing at touchdown to its full
    /// value over this deflection, c_j = min(1, delta_j / delta_s). Default 1 mm (MODEL.md 1.1).
    pub contact_ramp: f64,
}

/// Rod bushings: damping (MODEL.md section 2) and the optional progressive characteristic
/// (MODEL.md 4.2, 1.3).
#[derive(Clone, Debug, PartialEq)]
pub struct Bushings {
    /// Each rod's loss factor beta_b,i: c_i = beta_b,i k_i, s. Default 5e-4 for every rod
    /// (assumed; MODEL.md 4.2, 1.4: one value or one per rod).
    pub loss_factor: [f64; RODS],
    /// Progression delta_p of each rod's bushings, m: F(delta) = k (delta + delta^3 /
    /// (3 delta_p^2)), the tangent doubling at delta_p. None (the default): linear.
    pub progression: Option<[f64; RODS]>,
}

/// The road of an event (MODEL.md 4.7): a kind of the table `road::kinds::KINDS`, the
/// values of its own parameters (SI, in the table's order) and a profile's points. The
/// triangle's height and base and the trapezoid's height are the event's `bump_height` and
/// `bump_base` (one `height_mm` in files). `Default` is the paper's triangle.
#[derive(Clone, Debug, PartialEq, Default)]
pub struct RoadKind {
    /// Index into `KINDS`.
    pub index: usize,
    /// One per own parameter of the kind (`Kind::own`), m (a count as a number).
    pub values: Vec<f64>,
    /// A profile's vertices (s, z), m, the first at (0, 0); empty for the other kinds.
    pub points: Vec<[f64; 2]>,
}

impl RoadKind {
    /// The kind called `name` with its own parameters' `values`, for code that names a kind
    /// literally. Panics where the table has no such kind or it takes another number of
    /// values.
    pub fn of(name: &str, values: &[f64]) -> Self {
        let index = kinds::kind(name).unwrap_or_else(|| panic!("no road kind {name:?}"));
        assert_eq!(KINDS[index].own().count(), values.len(), "{name}'s values");
        Self {
            index,
            values: values.to_vec(),
            points: Vec::new(),
        }
    }

    /// A profile of the vertices `points`, m.
    pub fn profile(points: Vec<[f64; 2]>) -> Self {
        Self {
            points,
            ..Self::of("profile", &[])
        }
    }

    /// The kind's entry in the table.
    pub fn kind(&self) -> &'static Kind {
        &KINDS[self.index]
    }

    /// The kind's name in files.
    pub fn name(&self) -> &'static str {
        self.kind().name
    }

    /// Whether the road is the paper's triangle.
    pub fn is_triangle(&self) -> bool {
        self.index == kinds::TRIANGLE
    }

    /// The profile's vertices (s, z), m; `triangle` is the event's (height, base), the values
    /// of the parameters the kind shares with the event.
    pub fn vertices(&self, triangle: [f64; 2]) -> Vec<[f64; 2]> {
        let kind = self.kind();
        let mut own = self.values.iter();
        let values: Vec<f64> = kind
            .params
            .iter()
            .filter(|p| p.class != Class::Points)
            .map(|p| match p.place {
                RoadPlace::Height => triangle[0],
                RoadPlace::Base => triangle[1],
                RoadPlace::Own => own.next().copied().unwrap_or(f64::NAN),
            })
            .collect();
        (kind.vertices)(&values, &self.points)
    }
}

/// The road test: a triangular bump crossed at constant speed (MODEL.md section 4.7).
#[derive(Clone, Debug, PartialEq)]
pub struct BumpEvent {
    /// Forward speed v, m/s. Default 60 km/h.
    pub speed: f64,
    /// Bump height, m. Default 0.05.
    pub bump_height: f64,
    /// Bump base length, m. Default 0.20.
    pub bump_base: f64,
    /// Radius r_f of the arcs that round the bump's two feet and its apex, m. Default 10 mm
    /// (MODEL.md 1.1); 0 gives sharp corners.
    pub fillet_radius: f64,
    /// Distance of the bump's start ahead of the hub at t = 0, m. Default 0.5.
    pub lead: f64,
    /// The road's kind (MODEL.md 4.7); default the paper's triangle of `bump_height` and
    /// `bump_base`.
    pub road: RoadKind,
    /// Fixed RK4 step dt, s. Default 1e-4.
    pub step: f64,
    /// Number of steps; the event lasts steps * dt. Default 10,000 (1 s).
    pub steps: u32,
}

/// One K&C criterion: recommended range and target of a response, rad.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Criterion {
    pub range: [f64; 2],
    pub target: f64,
}

impl Criterion {
    /// A criterion whose target is the middle of its range (assumed by MODEL.md).
    pub fn mid(lo_deg: f64, hi_deg: f64) -> Self {
        let (lo, hi) = (lo_deg.to_radians(), hi_deg.to_radians());
        Self {
            range: [lo, hi],
            target: 0.5 * (lo + hi),
        }
    }
}

/// The K&C specification (MODEL.md section 3, paper Table 1). Loads are 1 kN.
#[derive(Clone, Debug, PartialEq)]
pub struct KcSpec {
    /// Magnitude of the load increment of each case, N. Default 1000.
    pub load: f64,
    /// r1: eps_z under braking (M1).
    pub r1: Criterion,
    /// r2: eps_z under driving (M2).
    pub r2: Criterion,
    /// r3: eps_z under cornering (M3).
    pub r3: Criterion,
    /// r5: eps_x under cornering (M3).
    pub r5: Criterion,
    /// Whether brake_band (MODEL.md 5.1) is computed with the K&C: set where a study names
    /// the criterion (in `[objectives] criteria` or NSGA-II's objectives), not a field of the
    /// file. Default false: a study without it computes what it always did.
    pub brake_band: bool,
}

/// The design box and the baseline (MODEL.md section 2).
#[derive(Clone, Debug, PartialEq)]
pub struct DesignSpace {
    /// Lower and upper stiffness bound, N/m. Default 0.14 .. 14 kN/mm.
    pub bounds: [f64; 2],
    /// The design evaluated when none is given, N/m. Default C0 = [5, 8, 1.5, 3, 1.5] kN/mm.
    pub baseline: [f64; RODS],
    /// The design factors beside k (MODEL.md 2.1, a study's `[[factors]]`), in file order;
    /// none by default: the design is k1..k5.
    pub factors: Vec<Factor>,
}

/// Table A1 (mm): A1..A6.
const BODY_POINTS_MM: [[f64; 3]; 6] = [
    [-103.2, -490.6, -65.6],
    [309.3, -204.6, -49.6],
    [200.8, -283.6, -11.6],
    [205.8, -269.6, 95.4],
    [-1.7, -349.6, 118.4],
    [-96.0, -52.9, 156.5],
];
/// Table A1 (mm): B1..B5, C1.
const CARRIER_POINTS_MM: [[f64; 3]; 6] = [
    [-47.8, -50.1, -87.9],
    [34.9, -77.3, -133.8],
    [139.1, -47.4, -42.1],
    [76.9, -59.7, 85.9],
    [6.3, -52.2, 119.9],
    [0.0, 5.6, -302.0],
];
const CARRIER_CG_MM: [f64; 3] = [6.3, -52.2, 119.9];

fn mm3(p: [f64; 3]) -> [f64; 3] {
    p.map(|c| c * MM)
}

impl Default for Vehicle {
    fn default() -> Self {
        Self {
            body_points: BODY_POINTS_MM.map(mm3),
            carrier_points: CARRIER_POINTS_MM.map(mm3),
            carrier_cg: mm3(CARRIER_CG_MM),
            sprung_mass: 450.0,
            wheel_mass: 16.0,
            carrier_mass: 18.0,
            rod_masses: [3.0, 3.0, 1.8, 1.0, 1.0],
            wheel_inertia_xx_zz: 0.7,
            wheel_inertia_yy: 1.4,
            carrier_inertia: [0.25, 0.3, 0.2, 0.01, 0.015, 0.05],
            moment_arm: 0.31,
            pneumatic_trail: 0.03,
            gravity: 9.81,
        }
    }
}

impl Default for SpringDamperModule {
    fn default() -> Self {
        Self {
            coil_rate: 32.0 * N_PER_MM,
            bumper_gap: 50.0 * MM,
            bumper_k1: 100.0 * N_PER_MM,
            bumper_k2: 20.0 * N_PER_MM / MM,
            rebound_gap: 70.0 * MM,
            rebound_rate: 200.0 * N_PER_MM,
            top_mount_rate: 2000.0 * N_PER_MM,
            damper_extension: DamperBranch {
                knee: 0.13,
                low: 3500.0,
                high: 1200.0,
            },
            damper_compression: DamperBranch {
                knee: 0.13,
                low: 1300.0,
                high: 500.0,
            },
        }
    }
}

impl Default for Tire {
    fn default() -> Self {
        Self {
            unloaded_radius: 0.316,
            ray_half_angle: 60f64.to_radians(),
            ray_count: 121,
            interradial_ratio: 0.5,
            damping: 5.8e-4,
            vertical_rate: 280.0 * N_PER_MM,
            calibration_step: 1.0 * MM,
            contact_ramp: 1.0 * MM,
        }
    }
}

impl Default for Bushings {
    fn default() -> Self {
        Self {
            loss_factor: [5e-4; RODS],
            progression: None,
        }
    }
}

impl Default for BumpEvent {
    fn default() -> Self {
        Self {
            speed: 60.0 / 3.6,
            bump_height: 0.05,
            bump_base: 0.20,
            fillet_radius: 10.0 * MM,
            lead: 0.5,
            road: RoadKind::default(),
            step: 1e-4,
            steps: 10_000,
        }
    }
}

impl BumpEvent {
    /// Event duration steps * dt, s.
    pub fn duration(&self) -> f64 {
        self.steps as f64 * self.step
    }

    /// The bump's start in the model frame at (fractional) step `step`, m: lead - v step dt,
    /// the time never accumulated. Every backend forms it here in f64 and rounds it once.
    pub fn road_position(&self, step: f64) -> f64 {
        self.lead - self.speed * (step * self.step)
    }
}

impl Default for KcSpec {
    fn default() -> Self {
        Self {
            load: 1000.0,
            r1: Criterion::mid(-0.1, 0.0),
            r2: Criterion::mid(0.0, 0.15),
            r3: Criterion::mid(-0.05, 0.0),
            r5: Criterion::mid(-0.3, 0.0),
            brake_band: false,
        }
    }
}

impl DesignSpace {
    /// Whether a stiffness (N/m) lies in the box. A tolerance of a part in 1e12 lets the
    /// bounds themselves round-trip through kN/mm; NaN is outside.
    pub fn contains(&self, k: f64) -> bool {
        let [lo, hi] = self.bounds;
        k >= lo * (1.0 - 1e-12) && k <= hi * (1.0 + 1e-12)
    }

    /// The dimension of the design vector: five stiffnesses and the factors.
    pub fn dimension(&self) -> usize {
        RODS + self.factors.len()
    }
}

impl Default for DesignSpace {
    fn default() -> Self {
        Self {
            bounds: [0.14 * KN_PER_MM, 14.0 * KN_PER_MM],
            baseline: [5.0, 8.0, 1.5, 3.0, 1.5].map(|k| k * KN_PER_MM),
            factors: Vec::new(),
        }
    }
}

// ------------------------------------------------------------------------------------------
// Design factors (MODEL.md 2.1, 1.4): numbers of the car that a study varies beside k, each
// with its bounds and scale, and the place in [`Params`] it fills. A candidate's car is the
// scenario's with its factors' values put in ([`Factor::apply`]); everything derived from the
// car is derived again from it (`Model::car`).

/// The numbers of a field in [`Params`] (SI): one for a scalar, three for a joint, five for a
/// per-rod list; None where the scenario does not hold them (a progression on linear
/// bushings).
pub type Access = fn(&mut Params) -> Option<&mut [f64]>;

/// Where a factor's value goes.
#[derive(Clone, Copy)]
pub struct Place {
    pub access: Access,
    /// Which of the field's numbers: None for every one (one value shared by all rods).
    pub index: Option<usize>,
    /// SI units per unit of the factor (1e-3 for mm).
    pub si: f64,
    /// A joint coordinate: the factor is an offset from the scenario's value (MODEL.md 2.1).
    pub offset: bool,
}

/// How a factor's bounds map onto u in [0, 1].
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Scale {
    /// u = (x - lo) / (hi - lo).
    Linear,
    /// u = ln(x / lo) / ln(hi / lo): positive quantities spanning a decade or more.
    Log,
}

impl Scale {
    pub const NAMES: [&'static str; 2] = ["linear", "log"];

    pub fn name(self) -> &'static str {
        match self {
            Scale::Linear => "linear",
            Scale::Log => "log",
        }
    }

    /// The value at u (clamped to [0, 1]) between `lo` and `hi` on this scale.
    pub fn at(self, lo: f64, hi: f64, u: f64) -> f64 {
        let u = u.clamp(0.0, 1.0);
        match self {
            Scale::Linear => lo + u * (hi - lo),
            Scale::Log => lo * (hi / lo).powf(u),
        }
    }
}

/// One design factor, in its own terms (the field's user unit; a joint's offset in mm).
#[derive(Clone)]
pub struct Factor {
    /// Its name in rows and columns, e.g. `a4_y`.
    pub name: String,
    /// The field it varies, as the study names it, e.g. `vehicle.a4_mm.y`.
    pub field: String,
    /// The factor's unit as users read it, e.g. `mm`.
    pub unit: &'static str,
    pub lo: f64,
    pub hi: f64,
    pub scale: Scale,
    /// The scenario's own value (0 for a joint's offset): C0's, inside [lo, hi].
    pub baseline: f64,
    pub place: Place,
}

impl std::fmt::Debug for Factor {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Factor")
            .field("name", &self.name)
            .field("field", &self.field)
            .field("lo", &self.lo)
            .field("hi", &self.hi)
            .field("scale", &self.scale)
            .field("baseline", &self.baseline)
            .finish()
    }
}

impl PartialEq for Factor {
    /// Factors are equal when they name the same field the same way with the same bounds
    /// (the access is that field's, so it is not compared).
    fn eq(&self, o: &Self) -> bool {
        self.name == o.name
            && self.field == o.field
            && self.lo.to_bits() == o.lo.to_bits()
            && self.hi.to_bits() == o.hi.to_bits()
            && self.scale == o.scale
            && self.baseline.to_bits() == o.baseline.to_bits()
            && self.place.index == o.place.index
            && self.place.offset == o.place.offset
            && self.place.si.to_bits() == o.place.si.to_bits()
    }
}

/// Why a factor's value cannot be put into a car.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum FactorError {
    #[error("factor {name} = {value} is not a finite number")]
    NotFinite { name: String, value: f64 },
    #[error("factor {name} = {value} {unit} is outside its bounds {lo}..{hi}")]
    OutOfBounds {
        name: String,
        value: f64,
        unit: &'static str,
        lo: f64,
        hi: f64,
    },
    #[error("factor {name}: the scenario does not hold {field}")]
    Absent { name: String, field: String },
}

impl Factor {
    /// The value at the normalized variable u (clamped to [0, 1]).
    pub fn from_unit(&self, u: f64) -> f64 {
        self.scale.at(self.lo, self.hi, u)
    }

    /// The normalized variable of `x`.
    pub fn to_unit(&self, x: f64) -> f64 {
        match self.scale {
            Scale::Linear => (x - self.lo) / (self.hi - self.lo),
            Scale::Log => (x / self.lo).ln() / (self.hi / self.lo).ln(),
        }
    }

    /// Whether `x` is the scenario's own value, bit for bit: the car is then the scenario's.
    pub fn at_baseline(&self, x: f64) -> bool {
        x.to_bits() == self.baseline.to_bits()
    }

    /// Checks a value given by a user (`evaluate`, `--factor`): finite and inside the bounds.
    pub fn check(&self, x: f64) -> Result<(), FactorError> {
        if !x.is_finite() {
            return Err(FactorError::NotFinite {
                name: self.name.clone(),
                value: x,
            });
        }
        if !(self.lo..=self.hi).contains(&x) {
            return Err(FactorError::OutOfBounds {
                name: self.name.clone(),
                value: x,
                unit: self.unit,
                lo: self.lo,
                hi: self.hi,
            });
        }
        Ok(())
    }

    /// Puts `x` into `params`, a copy of the scenario's: a joint's offset moves the scenario's
    /// coordinate, any other value replaces the field's. At the baseline nothing changes, so
    /// the car is the scenario's bit for bit.
    pub fn apply(&self, params: &mut Params, x: f64) -> Result<(), FactorError> {
        if self.at_baseline(x) {
            return Ok(());
        }
        let Some(slots) = (self.place.access)(params) else {
            return Err(FactorError::Absent {
                name: self.name.clone(),
                field: self.field.clone(),
            });
        };
        let put = |s: &mut f64| {
            *s = if self.place.offset {
                *s + x * self.place.si
            } else {
                x * self.place.si
            }
        };
        match self.place.index {
            Some(i) => put(&mut slots[i]),
            None => slots.iter_mut().for_each(put),
        }
        Ok(())
    }
}

/// The scenario's parameters with every factor of `factors` at its value of `values`.
pub fn car_params(
    params: &Params,
    factors: &[Factor],
    values: &[f64],
) -> Result<Params, FactorError> {
    let mut p = params.clone();
    for (f, &x) in factors.iter().zip(values) {
        f.apply(&mut p, x)?;
    }
    Ok(p)
}

#[cfg(test)]
mod factor_tests {
    use super::*;

    fn a4_y() -> Factor {
        Factor {
            name: "a4_y".into(),
            field: "vehicle.a4_mm.y".into(),
            unit: "mm",
            lo: -5.0,
            hi: 5.0,
            scale: Scale::Linear,
            baseline: 0.0,
            place: Place {
                access: |p| Some(&mut p.vehicle.body_points[3][..]),
                index: Some(1),
                si: 1e-3,
                offset: true,
            },
        }
    }

    #[test]
    fn an_offset_moves_the_joint_and_the_baseline_changes_nothing() {
        let p = Params::default();
        let f = a4_y();
        let moved = car_params(&p, std::slice::from_ref(&f), &[4.0]).unwrap();
        let want = p.vehicle.body_points[3][1] + 4e-3;
        assert_eq!(moved.vehicle.body_points[3][1], want);
        assert_eq!(moved.vehicle.body_points[3][0], p.vehicle.body_points[3][0]);
        assert_eq!(car_params(&p, &[f], &[0.0]).unwrap(), p);
    }

    #[test]
    fn a_shared_value_fills_every_rod_and_an_absent_field_is_an_error() {
        let f = Factor {
            name: "progression".into(),
            field: "bushings.progression_mm".into(),
            unit: "mm",
            lo: 0.5,
            hi: 20.0,
            scale: Scale::Log,
            baseline: 2.0,
            place: Place {
                access: |p| p.bushings.progression.as_mut().map(|a| &mut a[..]),
                index: None,
                si: 1e-3,
                offset: false,
            },
        };
        let mut p = Params::default();
        assert!(matches!(
            f.apply(&mut p, 3.0),
            Err(FactorError::Absent { .. })
        ));
        p.bushings.progression = Some([2e-3; 5]);
        f.apply(&mut p, 3.0).unwrap();
        assert_eq!(p.bushings.progression, Some([3.0 * 1e-3; 5]));
    }

    #[test]
    fn unit_maps_round_trip_on_both_scales() {
        let mut f = a4_y();
        for scale in [Scale::Linear, Scale::Log] {
            f.scale = scale;
            (f.lo, f.hi) = if scale == Scale::Log {
                (0.5, 20.0)
            } else {
                (-5.0, 5.0)
            };
            for u in [0.0, 0.25, 0.5, 1.0] {
                assert!((f.to_unit(f.from_unit(u)) - u).abs() < 1e-12);
            }
            assert_eq!(f.from_unit(0.0), f.lo);
            assert!((f.from_unit(1.0) - f.hi).abs() < 1e-12 * f.hi.abs());
        }
        assert!(f.check(f64::NAN).is_err() && f.check(30.0).is_err() && f.check(1.0).is_ok());
    }
}
