#!/usr/bin/env python3
"""Writes the fault suite (issue #15): each fault alone and some together, on the paper's two
worlds (`paper-lab`: no obstacles, eight magnets; `paper-obstacles`: the paper's box and
cylinder), so that what a fault does is seen against a run whose figures are known.

Run from this folder: `python3 generate.py`. The files it writes are committed; this script is
how they were made. `measure.py` runs them and prints the tables of `docs/reliability.md`.

Each world's name says its fault and its base: `<fault>-lab` or `<fault>-obstacles`. Times:
in `paper-lab` the robot starts at 2 s and crosses magnets A-D on the first straight by 15 s;
in `paper-obstacles` it meets the box at about 3 s and the cylinder at about 25 s.
"""
import pathlib

HERE = pathlib.Path(__file__).resolve().parent
BASES = {
    "lab": (HERE.parent / "paper-lab.toml").read_text(),
    "obstacles": (HERE.parent / "paper-obstacles.toml").read_text(),
}


def fault(kind, start_s=None, end_s=None, **keys):
    lines = ["[[faults]]", f'kind = "{kind}"']
    if start_s is not None:
        lines.append(f"start_s = {start_s}")
    if end_s is not None:
        lines.append(f"end_s = {end_s}")
    for k, v in keys.items():
        lines.append(f'{k} = "{v}"' if isinstance(v, str) else f"{k} = {v}")
    return "\n".join(lines)


# (name, base, what it is, faults)
WORLDS = [
    ("encoders-stale", "lab", "encoders silent from 10 s", [fault("encoders_stale", 10.0)]),
    ("encoders-stale", "obstacles", "encoders silent from 12 s, beside the box", [fault("encoders_stale", 12.0)]),
    ("encoders-frozen", "lab", "encoder counts frozen from 10 s", [fault("encoders_frozen", 10.0)]),
    ("encoders-frozen", "obstacles", "encoder counts frozen from 12 s", [fault("encoders_frozen", 12.0)]),
    ("slip-burst", "lab", "slip 0.05 for 4 s from 8 s (a wet patch)", [fault("slip_burst", 8.0, 12.0, slip_std=0.05)]),
    ("slip-burst", "obstacles", "slip 0.05 for 4 s from 8 s", [fault("slip_burst", 8.0, 12.0, slip_std=0.05)]),
    ("gyro-step-10", "lab", "gyro bias +10 °/s from 10 s", [fault("gyro_bias_step", 10.0, bias_dps=10.0)]),
    ("gyro-step-1", "lab", "gyro bias +1 °/s from 10 s (below the check's budget)", [fault("gyro_bias_step", 10.0, bias_dps=1.0)]),
    ("gyro-step-10", "obstacles", "gyro bias −10 °/s from 10 s", [fault("gyro_bias_step", 10.0, bias_dps=-10.0)]),
    ("gyro-spike", "lab", "gyro +500 °/s for 50 ms at 10 s", [fault("gyro_spike", 10.0, 10.05, rate_dps=500.0)]),
    ("gyro-stuck", "lab", "gyro stuck from 10 s", [fault("gyro_stuck", 10.0)]),
    ("gyro-stuck", "obstacles", "gyro stuck from 10 s", [fault("gyro_stuck", 10.0)]),
    ("hall-dead", "lab", "Hall bar dead from 5 s", [fault("hall_bar_dead", 5.0)]),
    ("magnet-missed-1", "lab", "magnet C gives no field", [fault("magnet_missed", magnet="C")]),
    ("magnet-missed-2", "lab", "magnets C and D give no field", [fault("magnet_missed", magnet="C"), fault("magnet_missed", magnet="D")]),
    ("spurious-pattern", "lab", "bits 5-6 set for 0.3 s at 10 s (a steel plate)", [fault("spurious_pattern", 10.0, 10.3, pattern=96)]),
    ("sonar-nan-all", "obstacles", "every sonar NaN from 10 s", [fault("sonar_nan", 10.0)]),
    ("sonar-nan-one", "obstacles", "sonar 5 (7.5° right) NaN from 2 s", [fault("sonar_nan", 2.0, sensor=5)]),
    ("sonar-lost-all", "obstacles", "every sonar lost from 10 s", [fault("sonar_lost", 10.0)]),
    ("sonar-lost-one", "obstacles", "sonar 6 (7.5° left) lost from 2 s", [fault("sonar_lost", 2.0, sensor=6)]),
    ("sonar-phantom-10", "obstacles", "phantom echoes on every sonar, probability 0.1", [fault("sonar_phantom", probability=0.1)]),
    ("sonar-phantom-30", "obstacles", "phantom echoes on every sonar, probability 0.3", [fault("sonar_phantom", probability=0.3)]),
    ("sonar-stuck-one", "obstacles", "sonar 6 stuck from 2.5 s, facing the box", [fault("sonar_stuck", 2.5, sensor=6)]),
    ("sonar-crosstalk", "obstacles", "sonar 5 hears sonar 6", [fault("sonar_crosstalk", sensor=5, from_sensor=6)]),
    ("command-delay", "lab", "wheel commands 50 ms late", [fault("command_delay", delay_s=0.05)]),
    ("command-delay", "obstacles", "wheel commands 50 ms late", [fault("command_delay", delay_s=0.05)]),
    ("late-encoders", "obstacles", "encoder readings 30 ms late", [fault("late_readings", readings="encoders", delay_s=0.03)]),
    ("late-gyro", "lab", "gyro readings 30 ms late", [fault("late_readings", readings="gyro", delay_s=0.03)]),
    ("late-sonar", "obstacles", "sonar readings 100 ms late", [fault("late_readings", readings="ultrasonic", delay_s=0.1)]),
    ("out-of-order-gyro", "lab", "each second gyro reading after its successor", [fault("out_of_order", readings="gyro")]),
    ("out-of-order-encoders", "lab", "each second encoder reading after its successor", [fault("out_of_order", readings="encoders")]),
    ("out-of-order-sonar", "obstacles", "each second sonar reading after its successor", [fault("out_of_order", readings="ultrasonic")]),
    ("gyro-step-and-missed", "lab", "gyro bias +5 °/s from 10 s and magnet C missing", [fault("gyro_bias_step", 10.0, bias_dps=5.0), fault("magnet_missed", magnet="C")]),
    ("phantom-and-nan", "obstacles", "phantoms 0.2 on every sonar and sonar 5 NaN", [fault("sonar_phantom", probability=0.2), fault("sonar_nan", sensor=5)]),
    ("hall-dead-and-slip", "lab", "Hall bar dead from 5 s and slip 0.03 from 8 s", [fault("hall_bar_dead", 5.0), fault("slip_burst", 8.0, slip_std=0.03)]),
    ("late-and-delay", "obstacles", "encoders 20 ms late and commands 50 ms late", [fault("late_readings", readings="encoders", delay_s=0.02), fault("command_delay", delay_s=0.05)]),
]


def main():
    for old in HERE.glob("*.toml"):
        old.unlink()
    for name, base, what, faults in WORLDS:
        world = f"{name}-{base}"
        text = BASES[base]
        lines = text.splitlines()
        lines = [f'name = "{world}"' if line.startswith("name = ") else line for line in lines]
        header = f"# Generated by scenarios/faults/generate.py: {what}, on paper-{base}.\n"
        body = "\n".join(lines).rstrip() + "\n\n" + "\n\n".join(faults) + "\n"
        (HERE / f"{world}.toml").write_text(header + body)
    print(f"{len(WORLDS)} worlds")


if __name__ == "__main__":
    main()
