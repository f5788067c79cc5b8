//! The K&C rig's three load cases (paper Table 1: braking, driving, cornering) as wrenches
//! about B0, from the rig's load and the car's moment arm and trail: the leaf that the K&C
//! solve (`kc`) and the brake-vibration criterion's braking input (`brake`) both take.

use super::params::Params;

/// The three load cases of `params`' rig: braking, driving and cornering, each a wrench
/// [Fx, Fy, Fz, Mx, My, Mz] about B0, N and N m, for `params.kc.load` N.
pub fn load_cases(params: &Params) -> [[f64; 6]; 3] {
    let f = params.kc.load;
    let rw = params.vehicle.moment_arm;
    let t = params.vehicle.pneumatic_trail;
    let (fx_brake, fx_drive, fy) = (-f, f, -f);
    [
        [fx_brake, 0.0, 0.0, 0.0, -fx_brake * rw, 0.0],
        [fx_drive, 0.0, 0.0, 0.0, 0.0, 0.0],
        [0.0, fy, 0.0, fy * rw, 0.0, -fy * t],
    ]
}
