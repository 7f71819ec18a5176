#!/usr/bin/env python3
"""Write the hardware-like truth plant (data/bruce/plant_hardware.yaml) from the nominal one.

usage: scripts/make-hardware-plant.py [--seed N] [--spread 0.25] [--only DIFF[,DIFF...]]
                                     [NOMINAL.yaml] [OUT.yaml]
       (defaults: seed 1, data/bruce/plant.yaml, data/bruce/plant_hardware.yaml; needs PyYAML,
       Debian's python3-yaml)

--only keeps the nominal value of every difference not named (the ablation, scripts/hardware-ablation.py):
  mass      the 0.35 kg payload on the torso
  kdj       the per-joint draws of K, D and J
  friction  the sharp Coulomb law with its Stribeck rise
  backlash  the spring's dead band
  ground    ground friction 0.5 and the softer contact (stiffness, dissipation)
The draws are made whatever --only says, so a plant with `kdj` has the same K, D, J as the full one.

Every difference and its source is listed in docs/hardware_truth.md. The per-joint draws (K, D, J
uniform in nominal x [1 - spread, 1 + spread]) come from Python's Mersenne Twister seeded with
--seed, so the file is reproducible; the seed is written into its header. The draws are made in the
order of the nominal file's joints, K then D then J per joint.
"""
import argparse
import random

import yaml

# The differences that are not draws (docs/hardware_truth.md gives the reasons).
PAYLOAD = {"link": "base_link", "mass": 0.35, "position": [-0.03, 0.0, 0.10]}  # 4.45 -> 4.80 kg
COULOMB = 0.03          # F_c [N m] at the joint (motor side reflected through the gear)
STATIC = 0.045          # F_s [N m]: the Stribeck rise at rest, 1.5 F_c
STRIBECK_V = 0.05       # v_st [rad/s]
SHARP_V = 0.01          # v_s [rad/s] of the sign: 50x sharper than the identification model's 0.5
BACKLASH = 0.003        # b [rad] (0.17 deg) dead band of the spring
GROUND_MU = 0.5         # instead of 0.8
GROUND_K = 1.0e6        # [N/m^1.5] instead of 2e6: a softer floor and sole
GROUND_C = 3.0          # [s/m] instead of 2
DIFFERENCES = ["mass", "kdj", "friction", "backlash", "ground"]


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("nominal", nargs="?", default="data/bruce/plant.yaml")
    ap.add_argument("out", nargs="?", default="data/bruce/plant_hardware.yaml")
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--spread", type=float, default=0.25)
    ap.add_argument("--only", default=None, help="comma-separated differences to apply (default: all): "
                    + ", ".join(DIFFERENCES))
    a = ap.parse_args()
    if not (0 <= a.spread < 1):
        ap.error("--spread must be in [0, 1)")
    only = DIFFERENCES if a.only is None else [d for d in a.only.split(",") if d]
    bad = [d for d in only if d not in DIFFERENCES]
    if bad or (a.only is not None and not only):
        ap.error(f"--only: unknown difference {bad[0] if bad else repr(a.only)} (one of {', '.join(DIFFERENCES)})")
    on = {d: d in only for d in DIFFERENCES}
    nom = yaml.safe_load(open(a.nominal))
    rng = random.Random(a.seed)
    draw = lambda v: v * (1 + a.spread * (2 * rng.random() - 1))
    ed = nom.get("elastic_defaults", {})
    only_arg = "" if a.only is None else f" --only {','.join(only)}"
    lines = [
        "# BRUCE, hardware-like truth: the nominal plant (plant.yaml) changed the way the hardware differs",
        "# from it (docs/hardware_truth.md gives each difference, its size and its source).",
        f"# Written by scripts/make-hardware-plant.py --seed {a.seed} --spread {a.spread}{only_arg} from {a.nominal};",
        "# do not edit by hand: change the script and re-run it.",
        f"gravity: {nom.get('gravity', 9.80665)}",
        f"floating_base: {'true' if nom.get('floating_base', True) else 'false'}",
    ]
    if "held_defaults" in nom:
        hd = nom["held_defaults"]
        lines.append("held_defaults: {" + ", ".join(f"{k}: {v}" for k, v in hd.items()) + "}")
    lines.append("joints:")
    for name, j in nom["joints"].items():
        if j.get("mode") == "elastic":
            nominal = [j.get("stiffness", ed.get("stiffness", 200.0)),
                       j.get("motor_damping", ed.get("motor_damping", 0.01)),
                       j.get("motor_inertia", ed.get("motor_inertia", 0.00182))]
            drawn = [draw(v) for v in nominal]  # always drawn: the same stream with or without kdj
            K, D, J = drawn if on["kdj"] else nominal
            N = j.get("link_damping", ed.get("link_damping", 0.002))
            lim = j.get("torque_limit", ed.get("torque_limit", 0.0))
            entry = (f"  {name}: {{mode: elastic, stiffness: {K:.6g}, motor_damping: {D:.6g}, motor_inertia: {J:.6g}, "
                     f"link_damping: {N}, torque_limit: {lim}")
            if on["friction"]:
                entry += (f", motor_coulomb: {COULOMB}, motor_coulomb_velocity: {SHARP_V}, "
                          f"motor_static_friction: {STATIC}, motor_stribeck_velocity: {STRIBECK_V}")
            if on["backlash"]:
                entry += f", backlash: {BACKLASH}"
            lines.append(entry + "}")
        else:
            lines.append(f"  {name}: {{" + ", ".join(f"{k}: {v}" for k, v in j.items()) + "}")
    lines.append("actuators: [" + ", ".join(nom["actuators"]) + "]")
    c = nom["contact"]
    g = on["ground"]
    lines += ["contact:", f"  enabled: {'true' if c.get('enabled', True) else 'false'}",
              f"  stiffness: {GROUND_K if g else c.get('stiffness')}", f"  exponent: {c.get('exponent', 1.5)}",
              f"  dissipation: {GROUND_C if g else c.get('dissipation')}",
              f"  friction: {GROUND_MU if g else c.get('friction')}",
              f"  slip_velocity: {c.get('slip_velocity', 1e-4)}", f"  ground_height: {c.get('ground_height', 0.0)}",
              "  points:"]
    for k, p in c["points"].items():
        lines.append(f"    {k}: {{frame: {p['frame']}, position: {list(p['position'])}}}")
    if on["mass"]:
        lines += ["payloads:",
                  f"  electronics: {{link: {PAYLOAD['link']}, mass: {PAYLOAD['mass']}, position: {PAYLOAD['position']}}}"]
    open(a.out, "w").write("\n".join(lines) + "\n")
    print(f"make-hardware-plant: wrote {a.out} (seed {a.seed})")


if __name__ == "__main__":
    main()
