#!/usr/bin/env python3
"""Turns a bag of a run (cell.launch record:=<bag>, or replay.launch record:=<bag>) into PNG
figures like the paper's:

  <out>/<name>_distance.png  fig. 16: the distance of each inner camera, d_1(t) and d_2(t), the
                             fused d_near and the true minimum distance, with d_min and d_max;
  <out>/<name>_safety.png    figs. 18 and 19: the TCP speed, the safety signals (reduced speed,
                             Safe Tool Zone, Safe Stand Still, person in the cabin, camera-side
                             fault) and the motor power over time.

  ./cell env python3 scripts/plot_run.py BAG OUTDIR [--name NAME] [--title TITLE]

Time is the bag's data time from the scenario start (the simulator's clock starts at 1000 s);
the safety outputs after the simulator's last data (the stop for the inputs ending) are cut.
Uses Debian's matplotlib (Agg, no display needed)."""
import argparse
import math
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import rosbag  # noqa: E402

CLOCK_START_S = 1000.0
CAMERAS = ("kinect_inner_left", "kinect_inner_right")
TOPICS = ["/%s/distance" % c for c in CAMERAS] + [
    "/depth_safety/distance", "/ground_truth/distance", "/robot/status", "/safety/state", "/scanner_zones/state"]


def read(bag_path):
    """Per topic: a list of (time s since the scenario start, message), in bag order."""
    series = {t: [] for t in TOPICS}
    with rosbag.Bag(bag_path) as bag:
        for topic, msg, _ in bag.read_messages(topics=TOPICS):
            series[topic].append((msg.header.stamp.to_sec() - CLOCK_START_S, msg))
    for values in series.values():
        values.sort(key=lambda v: v[0])
    # The run's end: the simulator stops, its data stop, and the safety manager stops the robot
    # for that (the inputs went missing). Not part of the experiment: cut at the last ground truth.
    truth = series["/ground_truth/distance"]
    if truth:
        end = truth[-1][0] - 0.05
        for topic in ("/safety/state", "/scanner_zones/state", "/depth_safety/distance"):
            series[topic] = [v for v in series[topic] if v[0] <= end]
    return series


def finite(value):
    return value if value is not None and math.isfinite(value) else float("nan")


def plot_distance(series, path, title):
    fig, ax = plt.subplots(figsize=(9, 4.2))
    for camera, colour, label in ((CAMERAS[0], "tab:blue", "$d_1$ (left inner camera)"),
                                  (CAMERAS[1], "tab:orange", "$d_2$ (right inner camera)")):
        samples = [(t, finite(m.distance_m) if m.valid else float("nan")) for t, m in series["/%s/distance" % camera]]
        if samples:
            ax.plot([s[0] for s in samples], [s[1] for s in samples], color=colour, lw=1.2, label=label)
    fused = series["/depth_safety/distance"]
    if fused:
        ax.plot([t for t, _ in fused], [finite(m.distance_m) if m.valid else float("nan") for _, m in fused],
                color="black", lw=0.8, alpha=0.6, label="$d_{near}$ (fused)")
    states = series["/safety/state"]
    if states:  # the thresholds are the safety manager's (in force: d_min raised to S_p when in use)
        d_min, d_max = states[-1][1].d_min_m, states[-1][1].d_max_m
        ax.axhline(d_max, color="tab:green", ls="--", lw=1, label="$d_{max}$ = %.2f m" % d_max)
        ax.axhline(d_min, color="tab:red", ls="--", lw=1, label="$d_{min}$ = %.2f m" % d_min)
    truth = series["/ground_truth/distance"]
    if truth:
        ax.plot([t for t, _ in truth], [finite(m.min_distance_m) for _, m in truth], color="grey", ls=":", lw=1.2,
                label="true minimum distance")
    ax.set_xlabel("time [s]")
    ax.set_ylabel("distance [m]")
    ax.set_ylim(0.0, 1.2)
    ax.set_title(title + " - distances (nothing within rho = 0.5 m: not drawn)")
    ax.grid(alpha=0.3)
    ax.legend(loc="upper right", fontsize=8)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def steps(samples, value):
    """x, y of a step plot of value(message) over the samples."""
    return [t for t, _ in samples], [value(m) for _, m in samples]


def plot_safety(series, path, title):
    fig, (speed_ax, signal_ax, power_ax) = plt.subplots(3, 1, figsize=(9, 7), sharex=True,
                                                        gridspec_kw={"height_ratios": [2, 2, 1]})
    robot = series["/robot/status"]
    if robot:
        x, y = steps(robot, lambda m: m.tcp_speed_mm_s)
        speed_ax.plot(x, y, color="tab:blue", lw=1.2, label="TCP speed")
        x, y = steps(robot, lambda m: m.programmed_speed_mm_s)
        speed_ax.plot(x, y, color="grey", ls=":", lw=1, label="programmed")
    speed_ax.set_ylabel("TCP speed [mm/s]")
    speed_ax.grid(alpha=0.3)
    speed_ax.legend(loc="upper right", fontsize=8)
    speed_ax.set_title(title + " - speed, safety signals, motor power")

    states = series["/safety/state"]
    scanners = series["/scanner_zones/state"]
    signals = []
    if states:
        signals += [
            ("reduced speed (d <= d_max)", lambda m: m.state == "REDUCED_SPEED", states),
            ("Safe Tool Zone (protective stop)", lambda m: m.state == "PROTECTIVE_STOP", states),
            ("Safe Stand Still (emergency stop)", lambda m: m.state == "EMERGENCY_STOP", states),
            ("collaborative cap (camera fault)", lambda m: m.state == "COLLABORATIVE_CAP", states),
        ]
    if scanners:
        signals.append(("person in the cabin (scanners)", lambda m: m.persons_in_cabin > 0, scanners))
    for i, (label, on, samples) in enumerate(reversed(signals)):
        x, y = steps(samples, lambda m, on=on, i=i: i * 1.5 + (1.0 if on(m) else 0.0))
        signal_ax.step(x, y, where="post", lw=1.3)
        signal_ax.text(0.005, (i * 1.5 + 0.35) / (len(signals) * 1.5), label, transform=signal_ax.transAxes, fontsize=8)
    signal_ax.set_yticks([])
    signal_ax.set_ylim(-0.2, len(signals) * 1.5)
    signal_ax.set_ylabel("signals")
    signal_ax.grid(alpha=0.3, axis="x")

    if robot:
        x, y = steps(robot, lambda m: 1.0 if m.motors_on else 0.0)
        power_ax.step(x, y, where="post", color="tab:red", lw=1.3, label="motor power")
        x, y = steps(robot, lambda m: 1.0 if m.brakes_engaged else 0.0)
        power_ax.step(x, y, where="post", color="black", ls="--", lw=1, label="brakes")
    power_ax.set_ylim(-0.2, 1.3)
    power_ax.set_yticks([0, 1])
    power_ax.set_yticklabels(["off", "on"])
    power_ax.set_xlabel("time [s]")
    power_ax.grid(alpha=0.3)
    power_ax.legend(loc="center right", fontsize=8)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("bag")
    parser.add_argument("out_dir")
    parser.add_argument("--name", help="file name prefix (default: the bag's name)")
    parser.add_argument("--title", help="figure title (default: the name)")
    args = parser.parse_args()
    name = args.name or os.path.splitext(os.path.basename(args.bag))[0]
    title = args.title or name
    series = read(args.bag)
    missing = [t for t in ("/robot/status", "/safety/state") if not series[t]]
    if missing:
        sys.exit("plot_run: the bag has no %s (record a run with the safety manager: cell.launch record:=...)"
                 % ", ".join(missing))
    os.makedirs(args.out_dir, exist_ok=True)
    plot_distance(series, os.path.join(args.out_dir, name + "_distance.png"), title)
    plot_safety(series, os.path.join(args.out_dir, name + "_safety.png"), title)
    print("plot_run: wrote %s_distance.png and %s_safety.png in %s" % (name, name, args.out_dir))


if __name__ == "__main__":
    main()
