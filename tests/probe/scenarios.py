#!/usr/bin/env python3
"""Hostile-input probe of silentblock's scenario reader: hundreds of bad or odd files, each run
through `kc` (and `simulate` for the road-key cases), tallied by exit code, located messages and
silent acceptance of keys that must be refused. Usage: scenarios.py BINARY OUTDIR"""
import json, os, re, subprocess, sys, random, collections

B, OUT = sys.argv[1], sys.argv[2]
os.makedirs(OUT, exist_ok=True)
LOC = re.compile(r"\.toml:\d+:\d+")
cases = []  # (category, text, must_refuse, command)

SCALARS = {
  "vehicle": ["sprung_mass_kg", "wheel_mass_kg", "carrier_mass_kg", "wheel_inertia_xx_zz_kg_m2",
              "wheel_inertia_yy_kg_m2", "moment_arm_mm", "pneumatic_trail_mm", "gravity_m_s2"],
  "module": ["coil_rate_n_per_mm", "bumper_gap_mm", "bumper_k1_n_per_mm", "bumper_k2_n_per_mm2",
             "rebound_gap_mm", "rebound_rate_n_per_mm", "top_mount_rate_n_per_mm"],
  "tire": ["unloaded_radius_mm", "ray_half_angle_deg", "ray_count", "interradial_ratio", "damping_s",
           "vertical_rate_n_per_mm", "calibration_step_mm", "contact_ramp_mm"],
  "bushings": ["loss_factor_s", "progression_mm"],
  "event": ["speed_km_h", "bump_height_mm", "bump_base_mm", "fillet_radius_mm", "lead_mm",
            "step_s", "duration_s"],
  "kc": ["load_kn", "r1_target_deg"],
}
BAD = ['"x"', "nan", "inf", "-inf", "1e308", "-1e308", "5e-324", "0.0", "-1.0", "[1.0, 2.0]",
       "{ a = 1 }", "true"]
for sec, keys in SCALARS.items():
    for k in keys:
        for v in BAD:
            must = v in ('"x"', "nan", "inf", "-inf", "{ a = 1 }", "true")
            cases.append(("field", f"[{sec}]\n{k} = {v}\n", must, "kc"))
    cases.append(("field", f"[{sec}]\n{keys[0]}x = 1.0\n", True, "kc"))  # unknown key
cases.append(("field", "[optimise]\nmethod = \"cmaes\"\n", True, "kc"))
cases.append(("field", "[vehicle]\na1_mm = [1.0, 2.0]\n", True, "kc"))
cases.append(("field", "[vehicle]\na1_mm = [-47.8, -50.1, -87.9]\n", True, "kc"))  # on B1
cases.append(("field", "[vehicle]\nrod_masses_kg = [3.0, 3.0]\n", True, "kc"))
cases.append(("field", "[design]\nbaseline_kn_per_mm = [5.0, 8.0, 1.5, 3.0, 99.0]\n", True, "kc"))
cases.append(("field", "[design]\nbaseline_kn_per_mm = [5.0, 8.0, nan, 3.0, 1.5]\n", True, "kc"))
cases.append(("field", "[vehicle\n", True, "kc"))

KINDS = {
  "triangle": {"height_mm": 50.0, "base_mm": 200.0},
  "trapezoid": {"height_mm": 50.0, "ramp_mm": 100.0, "top_mm": 300.0},
  "ramp": {"rise_mm": 40.0, "length_mm": 80.0},
  "pothole": {"depth_mm": 30.0, "ramp_mm": 60.0, "floor_mm": 280.0},
  "profile": {"points_mm": [[0, 0], [100, 20], [200, 0]]},
}
FOREIGN = ["height_mm", "bump_height_mm", "base_mm", "bump_base_mm", "top_mm", "rise_mm",
           "length_mm", "depth_mm", "floor_mm", "ramp_mm", "points_mm", "amplitude_mm"]

def val(v):
    return json.dumps(v) if isinstance(v, list) else repr(float(v))

def ev(kind, keys, extra="", header="[[events]]\n"):
    s = header + (f'road = "{kind}"\n' if kind else "")
    for k, v in keys.items():
        s += f"{k} = {val(v)}\n"
    return s + extra

for kind, keys in KINDS.items():
    own = set(keys) | ({"bump_height_mm", "bump_base_mm"} if kind == "triangle" else set())
    if kind == "trapezoid":
        own |= {"bump_height_mm"}
    for f in FOREIGN:
        if f in own:
            continue
        v = [[0, 0], [50, 10], [100, 0]] if f == "points_mm" else 7.0
        # in an event
        cases.append(("road-key", ev(kind, {**keys, f: v}), True, "kc"))
        # inherited from [event]
        top = f'[event]\nroad = "{kind}"\n' + "".join(f"{k} = {val(x)}\n" for k, x in keys.items())
        cases.append(("road-key", top + f"[[events]]\nspeed_km_h = 30.0\n{f} = {val(v)}\n", True, "kc"))
    for k in keys:  # each required key missing
        inherits = kind == "triangle" or (kind == "trapezoid" and k == "height_mm")  # [event]'s bump
        cases.append(("road-missing", ev(kind, {a: b for a, b in keys.items() if a != k}), not inherits, "kc"))
    for k in keys:  # bad values
        for v in ["nan", "-1e308", "1e308", "0.0", '"x"']:
            if k == "points_mm":
                continue
            body = "".join(f"{a} = {val(b) if a != k else v}\n" for a, b in keys.items())
            cases.append(("road-value", f'[[events]]\nroad = "{kind}"\n' + body, v != "0.0" or kind != "ramp", "kc"))
cases.append(("road-value", ev("triangle", {"height_mm": 0.001, "base_mm": 200.0}), False, "kc"))
cases.append(("road-value", ev("triangle", {"height_mm": 150.0, "base_mm": 200.0}), True, "kc"))
cases.append(("road-value", ev("profile", {"points_mm": [[0, 0], [20000, 0]]}), True, "kc"))
pts = [[i * 0.1, 0] for i in range(100000)]
cases.append(("road-value", ev("profile", {"points_mm": pts[:1] + [[-1, 0]] + pts[2:]}), True, "kc"))
cases.append(("event", "[[events]]\nname = \"a\"\n[[events]]\nname = \"a\"\n", True, "kc"))
cases.append(("event", "[[events]]\nspeed_km_h = 30.0\n[[events]]\nspeed_km_h = 30.0\n", False, "kc"))
cases.append(("event", "[[events]]\nstep_s = 1e-4\n", True, "kc"))
cases.append(("event", "[[events]]\nduration_s = 2.0\n", False, "kc"))
cases.append(("event", "[[events]]\nspeedkmh = 2.0\n", True, "kc"))
for sh in ["1e308", "5e-324", "0.0", "-1.0", "nan", "inf", "1e-7", "1e7", '"x"']:
    cases.append(("share", f"[[events]]\nshare = {sh}\n[[events]]\nspeed_km_h = 30.0\n", sh not in ("1e-6", "1e6"), "kc"))
for p in ["0.001", "0.4", "0.5", "2.0", "-1.0", "nan", "[1.0, 2.0]", "[1.0, 2.0, 3.0, 4.0, 5.0]",
          "[1.0, 2.0, 3.0, 4.0, 5.0, 6.0]", "[1.0, 2.0, 3.0, 4.0, nan]", '"x"', "1e308"]:
    must = p not in ("0.5", "2.0", "[1.0, 2.0, 3.0, 4.0, 5.0]", "1e308")
    cases.append(("progression", f"[bushings]\nprogression_mm = {p}\n", must, "kc"))

tally = collections.Counter(); per = collections.defaultdict(collections.Counter)
silent, unlocated, long_msgs, panics = [], [], [], []
for i, (cat, text, must, cmd) in enumerate(cases):
    path = os.path.join(OUT, f"case{i:04d}.toml")
    with open(path, "w") as f:
        f.write(text)
    r = subprocess.run([B, cmd, "--scenario", path, "--json"], capture_output=True, text=True, timeout=120)
    rc = r.returncode
    tally[rc] += 1; per[cat][rc] += 1
    err = r.stderr.strip()
    if rc == 2 and not LOC.search(err):
        unlocated.append((path, err[:200]))
    if rc == 2 and len(err) > 400:
        long_msgs.append((path, len(err)))
    if rc not in (0, 1, 2):
        panics.append((path, rc, err[-200:]))
    if must and rc == 0:
        silent.append((cat, path))
n2 = tally[2]
print(f"runs {len(cases)}; exit codes {dict(sorted(tally.items()))}")
for cat, c in per.items():
    print(f"  {cat:14s} {dict(sorted(c.items()))}")
print(f"exit-2 messages located (file:line:col): {n2 - len(unlocated)}/{n2} = {100.0 * (n2 - len(unlocated)) / max(n2, 1):.1f} %")
print(f"must-refuse cases accepted (exit 0): {len(silent)}")
print(f"exit-2 messages over 400 characters: {len(long_msgs)}; exits other than 0/1/2: {len(panics)}")
with open(os.path.join(OUT, "report.json"), "w") as f:
    json.dump({"unlocated": unlocated, "silent": silent, "long": long_msgs, "panics": panics}, f, indent=1)
